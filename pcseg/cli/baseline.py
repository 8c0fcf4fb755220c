"""``pcseg baseline kmeans IN -o OUT.ply``: the paper's k-means comparison (Figure 9)."""

from __future__ import annotations

import argparse
import logging
import time

from .. import io
from ..baseline import KMeansSegmenter
from ..errors import InputError

log = logging.getLogger(__name__)


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("method", choices=["kmeans"], help="the baseline method")
    parser.add_argument("input", help="scan file (PLY, PCD, XYZ/PTS/TXT, OBJ, STL, OFF)")
    parser.add_argument("-o", "--output", required=True, help="labelled PLY to write")
    parser.add_argument(
        "--k", type=int, default=10, help="number of clusters (default 10, as in the paper)"
    )
    parser.add_argument("--seed", type=int, default=0, help="k-means seed (default 0)")
    parser.add_argument("--force", action="store_true", help="allow overwriting the input file")


def run(args: argparse.Namespace) -> int:
    if args.k < 1:
        raise InputError(f"--k should be at least 1, is {args.k}")
    output = io.check_output_path(args.output, [args.input], force=args.force)
    scan = io.read(args.input)
    start = time.perf_counter()
    model = KMeansSegmenter(n_clusters=args.k, random_state=args.seed).fit(scan.points)
    seconds = time.perf_counter() - start
    io.write_labelled(
        output,
        scan,
        model.labels_,
        label_kind="clusters",
        comments=[f"pcseg method kmeans k={args.k} seed={args.seed}"],
    )
    log.info("k-means (K=%d) of %d points in %.2f s -> %s", args.k, scan.n_points, seconds, output)
    return 0
