"""``pcseg synth``: generate synthetic human scans with true parts and landmarks.

One case::

    pcseg synth --pose hands_joined --seed 3 -o case.ply [--units mm] [--up y]
                [--floor] [--outliers] [--mesh] [--preview case.png]

writes ``case.ply`` (the cloud, geometry only), ``case.truth.ply`` (same
points with ``label``), ``case.landmarks.json`` (true landmarks and the case's
metadata) and, with ``--mesh``, ``case.mesh.ply``; existing files are kept
unless ``--force``. A dataset::

    pcseg synth --dataset DIR --n 60 [--seed S] [--preview-dir DIR] [--force]

cycles through every posture and varies body shape and scan settings, with
an ``index.json`` listing the cases.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InputError, WriteError


def add_args(parser: argparse.ArgumentParser) -> None:
    from data_synth.poses import POSES

    one = parser.add_argument_group("one case")
    one.add_argument("--pose", choices=POSES, help="posture of the person")
    one.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    one.add_argument("-o", "--output", metavar="CASE.ply", help="where the input cloud goes")
    one.add_argument("--units", choices=("m", "mm"), default="m", help="output units (default m)")
    one.add_argument("--up", choices=("z", "y"), default="z", help="output up axis (default z)")
    one.add_argument(
        "--floor", action="store_true", help="add floor points under the feet (label 0)"
    )
    one.add_argument("--outliers", action="store_true", help="add sparse stray points (label 0)")
    one.add_argument(
        "--cameras",
        type=int,
        default=6,
        metavar="N",
        help="depth cameras around the person, 4-8 (default 6), plus one above",
    )
    one.add_argument(
        "--points",
        type=int,
        default=None,
        metavar="N",
        help="body points to keep (default: random 30k-70k)",
    )
    one.add_argument(
        "--stature",
        type=float,
        default=None,
        metavar="M",
        help="stature in metres, 1.45-2.0 (default: random)",
    )
    one.add_argument("--sex", choices=("female", "male"), default=None, help="default: random")
    one.add_argument(
        "--girth", type=float, default=None, help="build, 0.75 slim .. 1.5 heavy (default: random)"
    )
    one.add_argument("--mesh", action="store_true", help="also write the labelled body mesh")
    one.add_argument("--preview", metavar="PNG", help="draw the true labels, front and side views")
    many = parser.add_argument_group("a dataset")
    many.add_argument("--dataset", metavar="DIR", help="generate a dataset into DIR")
    many.add_argument("--n", type=int, default=60, help="number of cases (default 60)")
    many.add_argument("--preview-dir", metavar="DIR", help="draw a preview PNG of every case here")
    parser.add_argument(
        "--force",
        action="store_true",
        help="write into a non-empty dataset folder / over existing files",
    )


def _shape_args(args: argparse.Namespace) -> dict | None:
    shape = {
        k: v
        for k, v in (("stature_m", args.stature), ("sex", args.sex), ("girth", args.girth))
        if v is not None
    }
    return shape or None


def _run_one(args: argparse.Namespace) -> int:
    from data_synth import generate_case, write_case
    from data_synth.case import case_paths

    if not args.pose:
        raise InputError("give --pose (one case) or --dataset DIR (many)")
    if not args.output:
        raise InputError("give -o CASE.ply: where to write the case")
    out = Path(args.output)
    if out.suffix.lower() != ".ply":
        raise InputError(f"{out}: the output should be a .ply file")
    paths = case_paths(out)
    if not out.parent.exists() and str(out.parent):
        raise WriteError(f"{out}: folder {out.parent} does not exist")
    wanted = [paths["input"], paths["truth"], paths["landmarks"]]
    wanted += [paths["mesh"]] if args.mesh else []
    wanted += [Path(args.preview)] if args.preview else []
    for p in wanted:
        if p.is_dir():
            raise WriteError(f"{p}: is a directory")
        if p.exists() and not args.force:
            raise WriteError(f"{p}: exists; refusing to overwrite it (pass --force)")
    case = generate_case(
        args.pose,
        args.seed,
        units=args.units,
        up=args.up,
        floor=args.floor,
        outliers=args.outliers,
        n_cameras=args.cameras,
        shape=_shape_args(args),
        n_points=args.points,
    )
    entry = write_case(case, out, mesh=args.mesh)
    if args.preview:
        from data_synth.preview import draw_preview

        draw_preview(case, args.preview)
    if args.quiet:
        return 0
    sys.stderr.write(
        f"pcseg synth: {entry['name']}: {args.pose}, {len(case.points)} points, "
        f"stature {case.meta['stature_m']:.2f} m -> "
        f"{', '.join(entry[k] for k in ('input', 'truth', 'landmarks'))}"
        + (f", {entry['mesh']}" if "mesh" in entry else "")
        + "\n"
    )
    return 0


def _run_dataset(args: argparse.Namespace) -> int:
    from data_synth import generate_dataset

    out = Path(args.dataset)
    if args.n < 1:
        raise InputError(f"--n should be at least 1, is {args.n}")
    if out.exists() and not out.is_dir():
        raise WriteError(f"{out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not args.force:
        raise WriteError(f"{out}: folder is not empty; refusing to write into it (pass --force)")
    preview_dir = Path(args.preview_dir) if args.preview_dir else None
    if preview_dir is not None:
        preview_dir.mkdir(parents=True, exist_ok=True)

    def progress(i: int, n: int, name: str) -> None:
        if not args.quiet:
            sys.stderr.write(f"\rpcseg synth: {i}/{n} {name}")
            sys.stderr.flush()

    def each(case, entry) -> None:
        if preview_dir is not None:
            from data_synth.preview import draw_preview

            draw_preview(case, preview_dir / f"{entry['name']}.png")

    index = generate_dataset(
        out, n=args.n, seed=args.seed, progress=progress, mesh=args.mesh, on_case=each
    )
    if not args.quiet:
        sys.stderr.write(f"\npcseg synth: wrote {args.n} cases, index {index}\n")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.dataset:
        if args.pose or args.output:
            raise InputError("--dataset makes many cases; leave out --pose and -o")
        return _run_dataset(args)
    return _run_one(args)
