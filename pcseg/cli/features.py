"""``pcseg features IN -o FEATURES.json [--figure PNG]``: HKS feature points of a scan.

Writes the candidate feature points (Section 5.1 of the paper, before the
semantic choice): for each its input index, xyz in input coordinates, score
and the diffusion times at which it was found; plus the frame guessed for the
scan and per-stage timings. ``--figure`` draws the paper's Figures 2, 3 and 5
for this scan.
"""

from __future__ import annotations

import argparse
import logging

from .. import io
from ..features import DEFAULT_MERGE_RADIUS, detect_features
from ..prepare import DEFAULT_TARGET_POINTS
from ..spectral import DEFAULT_N_EIGS
from ._frame import add_frame_args, units_value

log = logging.getLogger(__name__)


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("input", help="a scan: PLY, PCD, XYZ/PTS/TXT, OBJ, STL or OFF")
    parser.add_argument("-o", "--output", required=True, help="feature points JSON to write")
    parser.add_argument(
        "--figure", help="also draw the paper's Figures 2, 3, 5 for this scan (PNG)"
    )
    add_frame_args(parser)
    parser.add_argument("-k", type=int, default=5, help="neighbours of DHKS, eq. 12 (default 5)")
    parser.add_argument(
        "-l", type=int, default=50, help="points kept per diffusion time (default 50)"
    )
    parser.add_argument(
        "--n-times", type=int, default=8, help="number of diffusion times (default 8)"
    )
    parser.add_argument(
        "--times", type=float, nargs="+", help="diffusion times in m^2 (default: from the spectrum)"
    )
    parser.add_argument(
        "--n-eigs", type=int, default=DEFAULT_N_EIGS, help=f"eigenpairs (default {DEFAULT_N_EIGS})"
    )
    parser.add_argument(
        "--target-points",
        type=int,
        default=DEFAULT_TARGET_POINTS,
        help=f"working subsample size (default {DEFAULT_TARGET_POINTS})",
    )
    parser.add_argument(
        "--merge-radius",
        type=float,
        default=DEFAULT_MERGE_RADIUS,
        help=f"redundancy merge radius in sqrt(surface area) (default {DEFAULT_MERGE_RADIUS})",
    )
    parser.add_argument("--force", action="store_true", help="allow overwriting an input file")


def result_payload(result, points, source: str | None = None) -> dict:
    """The JSON document for a :class:`~pcseg.features.FeatureResult`."""
    prep = result.prepared
    idx = result.candidate_input_index
    cands = []
    for rank, (i, score, times) in enumerate(
        zip(idx, result.candidate_scores, result.candidate_times, strict=True)
    ):
        cands.append(
            {
                "rank": rank,
                "index": int(i),
                "xyz": [float(v) for v in points[i]],
                "score": float(score),
                "times": [float(t) for t in times],
            }
        )
    return {
        "input": source,
        "n_points": prep.n_input,
        "n_body": int(prep.body_mask.sum()),
        "n_working": prep.n_working,
        "units": prep.units,
        "scale_m_per_unit": prep.scale,
        "up_axis": prep.up_axis,
        "times_m2": [float(t) for t in result.times],
        "parameters": {
            "k": result.diagnostics["k"],
            "l": result.diagnostics["l"],
            "n_eigs": int(len(result.basis.evals)),
            "merge_radius_m": result.diagnostics["merge_radius_m"],
        },
        "timings_s": result.diagnostics["timings"],
        "candidates": cands,
    }


def run(args: argparse.Namespace) -> int:
    out = io.check_output_path(args.output, [args.input], args.force)
    fig = io.check_output_path(args.figure, [args.input], args.force) if args.figure else None
    scan = io.read(args.input)
    result = detect_features(
        scan.points,
        scan.faces,
        units=units_value(args.units),
        up=args.up,
        k=args.k,
        l=args.l,
        times=args.times,
        n_times=args.n_times,
        n_eigs=args.n_eigs,
        target_points=args.target_points,
        merge_radius=args.merge_radius,
    )
    io.write_json(out, result_payload(result, scan.points, str(args.input)))
    log.info("wrote %d candidates to %s", len(result.candidates), out)
    if fig is not None:
        from ..figures_features import features_figure

        features_figure(result, fig)
        log.info("wrote %s", fig)
    return 0
