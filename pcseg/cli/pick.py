"""``pcseg pick``: click the paper's 13 landmarks (Table 1 order) and save them as JSON.

The window names the landmark it wants next; shift+click puts it on the
surface point under the mouse, N skips it, U takes the last one back, Q
(or closing the window) saves, Esc cancels. The JSON is the one
``pcseg segment --landmarks`` reads.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from ..errors import InputError
from ..parts import LANDMARK_KEYS, LANDMARK_NAMES

log = logging.getLogger(__name__)


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.epilog = (
        "in the window: shift+click puts the landmark it asks for on the point "
        "under the mouse, N skips it, U (or Backspace) takes the last one back, "
        "Q (or Enter, or closing the window) saves, Esc cancels"
    )
    parser.add_argument("input", type=Path, help="scan to pick on (PLY, PCD, ...)")
    parser.add_argument(
        "-o", "--output", type=Path, required=True, metavar="L.json", help="landmarks JSON to write"
    )
    parser.add_argument(
        "--only",
        metavar="KEYS",
        help="comma-separated landmarks to ask for, in this order "
        "(fp1..fp13 or names like left_hand; default all 13)",
    )
    parser.add_argument(
        "--start",
        type=Path,
        metavar="L.json",
        help="landmarks to start from (e.g. pcseg's own); a skip keeps them",
    )
    parser.add_argument(
        "--size", default=None, metavar="WxH", help="window size in pixels (default 1280x900)"
    )
    parser.add_argument("--point-size", type=float, default=3.0, help="point size in pixels")
    parser.add_argument("--force", action="store_true", help="allow overwriting an input file")


def parse_keys(text: str | None) -> list[str]:
    """``"fp1,left_elbow"`` -> ``["fp1", "fp2"]``; None gives all 13 in Table 1 order."""
    if text is None:
        return list(LANDMARK_KEYS)
    by_name = {name: key for key, name in LANDMARK_NAMES.items()}
    keys = []
    for item in (part.strip() for part in text.split(",")):
        key = item if item in LANDMARK_NAMES else by_name.get(item)
        if key is None:
            raise InputError(f"--only: unknown landmark {item!r} (use fp1..fp13 or a name)")
        if key in keys:
            raise InputError(f"--only: {item!r} is given twice")
        keys.append(key)
    return keys


def run(args: argparse.Namespace) -> int:
    import viewer
    from pcseg.io import check_output_path, read, read_landmarks, write_landmarks

    from .view import parse_size

    keys = parse_keys(args.only)
    size = parse_size(args.size, (1280, 900))
    output = check_output_path(args.output, [args.input, args.start], force=args.force)
    scan = read(args.input)
    start = read_landmarks(args.start) if args.start is not None else {}
    pane = viewer.Pane(scan, args.input.name, start)
    landmarks, indices, cancelled = viewer.pick_landmarks(
        pane, keys=keys, size=size, point_size=args.point_size
    )
    if cancelled:
        log.warning("cancelled: nothing written")
        return 1
    if not landmarks:
        raise InputError("no landmarks were picked; nothing written")
    meta = {
        "source": "pcseg pick",
        "input": str(args.input),
        "positions": "the clicked points of the scan, on its surface",
        "picked": [k for k in LANDMARK_KEYS if k in indices],
        "point_index": {k: indices[k] for k in LANDMARK_KEYS if k in indices},
    }
    write_landmarks(output, landmarks, extra={"meta": meta})
    log.info("wrote %d landmarks to %s", len(landmarks), output)
    return 0
