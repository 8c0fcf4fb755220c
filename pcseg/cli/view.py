"""``pcseg view``: a cloud coloured by part in an Open3D window, or two side by side.

Keys in the window: P parts, H HKS (``[``/``]`` change the scale), C the
file's own colours, L landmarks on/off, Q quit. ``--screenshot PNG`` renders
the same view without anyone at the screen (in a private Xvfb when there is
no display).
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from ..errors import InputError

log = logging.getLogger(__name__)


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.epilog = (
        "keys in the window: P parts, H HKS ([ and ] change the scale), C the "
        "file's own colours, L landmarks on/off, Q quit; mouse: drag turns, "
        "ctrl+drag pans, wheel zooms"
    )
    parser.add_argument("file", nargs="?", type=Path, help="scan or result to show (PLY, ...)")
    parser.add_argument(
        "--compare",
        nargs=2,
        type=Path,
        metavar=("A", "B"),
        help="show two results side by side with linked views "
        "(e.g. k-means beside pcseg, or truth beside a result)",
    )
    parser.add_argument(
        "--landmarks",
        type=Path,
        metavar="L.json",
        help="landmarks to mark (of FILE, or of A with --compare); default: "
        "NAME.landmarks.json beside the file if there is one",
    )
    parser.add_argument(
        "--landmarks-b", type=Path, metavar="L.json", help="landmarks of B with --compare"
    )
    parser.add_argument("--no-landmarks", action="store_true", help="start with landmarks hidden")
    parser.add_argument(
        "--mode",
        choices=("parts", "hks", "file"),
        help="initial colouring (default: parts; the file's colours when "
        "it has colours but no labels)",
    )
    parser.add_argument(
        "--hks-scale",
        type=int,
        default=4,
        metavar="K",
        help="HKS time scale shown in HKS mode, 1 (finest) .. 8 (default 4)",
    )
    parser.add_argument(
        "--screenshot",
        type=Path,
        metavar="PNG",
        help="write the view to PNG and exit, without showing a window",
    )
    parser.add_argument(
        "--size",
        default=None,
        metavar="WxH",
        help="window size in pixels (default 1280x900; screenshots 1024x768)",
    )
    parser.add_argument("--point-size", type=float, default=3.0, help="point size in pixels")
    parser.add_argument(
        "--force", action="store_true", help="allow --screenshot to overwrite an input file"
    )


def parse_size(text: str | None, default: tuple[int, int]) -> tuple[int, int]:
    """``"1024x768"`` -> ``(1024, 768)``."""
    if text is None:
        return default
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise InputError(f"--size should look like 1024x768, is {text!r}") from None
    if not (64 <= width <= 8192 and 64 <= height <= 8192):
        raise InputError(f"--size should be between 64 and 8192 pixels a side, is {text!r}")
    return width, height


def sibling_landmarks(path: Path) -> Path | None:
    """``x.landmarks.json`` beside ``x.ply`` or ``x.truth.ply``, if it exists."""
    stem = path.name
    for suffix in (path.suffix, ".truth" + path.suffix):
        if stem.endswith(suffix):
            candidate = path.with_name(stem[: -len(suffix)] + ".landmarks.json")
            if candidate.exists():
                return candidate
    return None


def load_pane(path: Path, landmarks_path: Path | None):
    """Read a scan (and its landmarks) into a viewer pane."""
    from pcseg.io import read, read_landmarks
    from viewer import Pane

    scan = read(path)
    if landmarks_path is None:
        landmarks_path = sibling_landmarks(path)
        if landmarks_path is not None:
            log.info("showing the landmarks of %s", landmarks_path)
    landmarks = read_landmarks(landmarks_path) if landmarks_path is not None else {}
    title = path.name if scan.label_kind != "clusters" else f"{path.name} (clusters)"
    return Pane(scan, title, landmarks)


def run(args: argparse.Namespace) -> int:
    import viewer
    from pcseg.io import check_output_path

    if args.compare and args.file:
        raise InputError("give either FILE or --compare A B, not both")
    if not args.compare and not args.file:
        raise InputError("nothing to show: give FILE, or --compare A B")
    if not 1 <= args.hks_scale <= 8:
        raise InputError(f"--hks-scale should be 1..8, is {args.hks_scale}")
    if args.landmarks_b and not args.compare:
        raise InputError("--landmarks-b goes with --compare")
    size = parse_size(args.size, (1024, 768) if args.screenshot is not None else (1280, 900))
    paths = list(args.compare) if args.compare else [args.file]
    marks = [args.landmarks, args.landmarks_b][: len(paths)]
    if args.screenshot is not None:
        inputs = paths + [m for m in marks if m is not None]
        check_output_path(args.screenshot, inputs, force=args.force)
    panes = [load_pane(p, m) for p, m in zip(paths, marks, strict=True)]
    options = dict(
        mode=args.mode,
        point_size=args.point_size,
        hks_index=args.hks_scale - 1,
        show_landmarks=not args.no_landmarks,
    )
    if args.screenshot is not None:
        viewer.render(panes, screenshot=args.screenshot, size=size, **options)
    else:
        viewer.show(panes, size=size, **options)
    return 0
