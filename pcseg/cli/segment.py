"""``pcseg segment IN -o OUT.ply``: the paper's method, end to end."""

from __future__ import annotations

import argparse
import logging

import numpy as np

from .. import io
from ..errors import InputError
from ..segmenter import Segmenter
from ._frame import add_frame_args, units_value

log = logging.getLogger(__name__)


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("input", help="scan file (PLY, PCD, XYZ/PTS/TXT, OBJ, STL, OFF)")
    parser.add_argument("-o", "--output", required=True, help="labelled PLY to write")
    parser.add_argument(
        "--landmarks-out", help="write the 13 landmarks (and HKS candidates) as JSON"
    )
    parser.add_argument(
        "--landmarks", help="landmarks JSON overriding any subset of the automatic ones"
    )
    parser.add_argument(
        "--report", help="PNG picture of the result, front and side, with landmarks"
    )
    add_frame_args(parser)
    parser.add_argument("--force", action="store_true", help="allow overwriting the input file")


def run(args: argparse.Namespace) -> int:
    inputs = [args.input, args.landmarks]
    outputs = [o for o in (args.output, args.landmarks_out, args.report) if o]
    for out in outputs:
        io.check_output_path(out, inputs, force=args.force)
    if len(set(map(str, outputs))) != len(outputs):
        raise InputError("-o, --landmarks-out and --report must be different files")
    override = io.read_landmarks(args.landmarks) if args.landmarks else None
    scan = io.read(args.input)
    log.info(
        "read %s: %d points%s",
        args.input,
        scan.n_points,
        f", {len(scan.faces)} faces" if scan.is_mesh else "",
    )
    model = Segmenter(units=units_value(args.units), up=args.up, landmarks=override)
    model.fit(scan.points, scan.faces)
    seconds = model.diagnostics_["timings"]["total_s"]
    parts = np.unique(model.labels_[model.labels_ > 0]).size
    log.info(
        "segmented into %d parts in %.2f s (%d background points)",
        parts,
        seconds,
        int((model.labels_ == 0).sum()),
    )
    io.write_labelled(
        args.output, scan, model.labels_, label_kind="parts", comments=["pcseg method segment"]
    )
    log.info("wrote %s", args.output)
    if args.landmarks_out:
        prepared = model.prepared_
        io.write_landmarks(
            args.landmarks_out,
            model.landmarks_,
            confidence=model.confidence_,
            extra={
                "candidates": [
                    {"index": int(i), "xyz": p.tolist()}
                    for i, p in zip(
                        model.features_.candidate_input_index, model.candidates_, strict=True
                    )
                ],
                "meta": {
                    "units": prepared.units,
                    "up": prepared.up_axis,
                    "scale_m_per_unit": prepared.scale,
                    "seconds": seconds,
                    "overridden": sorted(override or {}),
                    "warnings": model.diagnostics_["warnings"],
                },
            },
        )
        log.info("wrote %s", args.landmarks_out)
    if args.report:
        from ..figures import body_view_frame, segmentation_report

        up = model.prepared_.rotation.T @ np.array([0.0, 0.0, 1.0])
        lm = model.landmarks_
        body = scan.points[model.labels_ > 0]
        frame = body_view_frame(body, up=up, left=lm["fp3"] - lm["fp6"])
        segmentation_report(
            scan.points,
            model.labels_,
            lm,
            frame,
            args.report,
            title=f"pcseg segment: {args.input}",
            candidates=model.candidates_,
        )
        log.info("wrote %s", args.report)
    return 0
