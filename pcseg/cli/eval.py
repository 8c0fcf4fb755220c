"""``pcseg eval``: score one result, or run the methods over a whole dataset.

One file: ``pcseg eval PRED.ply --truth GT.ply [--landmarks P.json --truth-landmarks T.json]``.
A dataset: ``pcseg eval --dataset DIR --method segment|kmeans|all [--out DIR] [--figure PNG]``
prints a markdown table per posture and overall, writes ``results.json`` and
``table.md``, and draws the comparison figure.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

import numpy as np

from .. import io
from ..errors import InputError
from ..evaluation import (
    METHODS,
    evaluate_dataset,
    load_index,
    markdown_table,
    score_files,
    summarise,
)

log = logging.getLogger(__name__)


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("prediction", nargs="?", help="a labelled PLY to score")
    parser.add_argument("--truth", help="ground-truth labelled PLY of the same points")
    parser.add_argument("--landmarks", help="predicted landmarks JSON")
    parser.add_argument("--truth-landmarks", help="true landmarks JSON")
    parser.add_argument(
        "--clusters",
        action="store_true",
        help="labels are clusters: map each to its majority part first "
        "(default: read from the file)",
    )
    parser.add_argument("--json", action="store_true", help="print the scores as JSON")
    parser.add_argument("--dataset", help="a data_synth dataset folder (with index.json)")
    parser.add_argument(
        "--method",
        default="all",
        choices=[*METHODS, "all"],
        help="method(s) to run over the dataset (default all)",
    )
    parser.add_argument(
        "--out",
        help="folder for predictions, results.json, table.md and the figure (default DATASET/eval)",
    )
    parser.add_argument("--figure", help="comparison figure PNG (default OUT/comparison.png)")
    parser.add_argument("--limit", type=int, help="only the first N cases")
    parser.add_argument("--seed", type=int, default=0, help="seed for methods with randomness")


def run(args: argparse.Namespace) -> int:
    if args.dataset:
        if args.prediction or args.truth:
            raise InputError("give either PRED.ply --truth GT.ply, or --dataset DIR, not both")
        return _run_dataset(args)
    if not args.prediction or not args.truth:
        raise InputError("give PRED.ply --truth GT.ply (or --dataset DIR)")
    if bool(args.landmarks) != bool(args.truth_landmarks):
        raise InputError("--landmarks and --truth-landmarks go together")
    scores = score_files(
        args.prediction,
        args.truth,
        pred_landmarks=args.landmarks,
        truth_landmarks=args.truth_landmarks,
        clusters=True if args.clusters else None,
    )
    if args.json:
        sys.stdout.write(json.dumps(io.to_jsonable(scores.to_dict()), indent=2) + "\n")
        return 0
    lines = [
        f"accuracy            {scores.accuracy:.4f}",
        f"mIoU (parts 1-11)   {scores.miou:.4f}",
        f"tolerant accuracy   {scores.tolerant_accuracy:.4f}  (points >2% of height from"
        " a boundary)",
        f"left/right          {'right' if scores.left_right_correct else 'SWAPPED'}",
    ]
    if scores.mapping is not None:
        lines.append(
            "clusters -> parts   " + ", ".join(f"{k}->{v}" for k, v in scores.mapping.items())
        )
    lines.append("part IoU")
    lines += [
        f"  {name:<16} {iou:.4f}" if not np.isnan(iou) else f"  {name:<16} -"
        for name, iou in scores.part_iou.items()
    ]
    if scores.landmark_error:
        lines.append(f"landmark error / height (median {scores.median_landmark_error:.4f})")
        lines += [f"  {key:<5} {err:.4f}" for key, err in scores.landmark_error.items()]
    sys.stdout.write("\n".join(lines) + "\n")
    return 0


def _progress(done: int, total: int, result) -> None:
    if result.scores is not None:
        what = f"acc {result.scores.accuracy:.3f} mIoU {result.scores.miou:.3f}"
    else:
        what = f"FAILED ({result.error})"
    log.info(
        "[%d/%d] %s %-13s %-8s %s  %.2f s",
        done,
        total,
        result.case,
        result.pose,
        result.method,
        what,
        result.seconds,
    )


def _run_dataset(args: argparse.Namespace) -> int:
    methods = list(METHODS) if args.method == "all" else [args.method]
    out = Path(args.out) if args.out else Path(args.dataset) / "eval"
    load_index(args.dataset)  # fail early on a bad dataset, before creating anything
    out.mkdir(parents=True, exist_ok=True)
    results = evaluate_dataset(
        args.dataset, methods, out, seed=args.seed, limit=args.limit, progress=_progress
    )
    summary = summarise(results)
    table = markdown_table(summary)
    failures = [r for r in results if r.error]
    if failures:
        table += "\nFailed cases:\n" + "".join(
            f"- {r.case} ({r.pose}, {r.method}): {r.error}\n" for r in failures
        )
    io.write_json(
        out / "results.json",
        {"summary": summary, "cases": [r.to_dict() for r in results]},
    )
    with io.atomic_path(out / "table.md") as tmp:
        tmp.write_text(table, encoding="utf-8")
    figure = Path(args.figure) if args.figure else out / "comparison.png"
    if any(r.error is None for r in results):
        _draw_comparison(args.dataset, results, figure)
        log.info("comparison figure: %s", figure)
    sys.stdout.write(table)
    log.info("results: %s", out / "results.json")
    return 0


def _draw_comparison(dataset: str, results: list, figure: Path) -> None:
    """One row per posture (its first case that no method failed on), truth beside each method."""
    from ..figures import body_view_frame, comparison_figure

    root, cases = load_index(dataset)
    by_name = {c["name"]: c for c in cases}
    methods = list(dict.fromkeys(r.method for r in results))
    first_case: dict[str, str] = {}
    failed = {r.case for r in results if r.error}
    for r in results:
        if r.case not in failed:
            first_case.setdefault(r.pose, r.case)
    rows = []
    for pose, name in first_case.items():
        entry = by_name[name]
        truth = io.read(root / entry["truth"])
        up = entry.get("up", "z")
        left = None
        if entry.get("landmarks"):
            lm = io.read_landmarks(root / entry["landmarks"])
            if "fp3" in lm and "fp6" in lm:
                left = lm["fp3"] - lm["fp6"]
        body = truth.points[truth.labels != 0]
        row = {
            "label": pose,
            "points": truth.points,
            "frame": body_view_frame(body, up=up, left=left),
            "labels": {"truth": truth.labels},
            "captions": {"truth": name},
        }
        for r in results:
            if r.case == name and r.output:
                row["labels"][r.method] = io.read(r.output).labels
                row["captions"][r.method] = f"acc {r.scores.accuracy:.2f} mIoU {r.scores.miou:.2f}"
        rows.append(row)
    comparison_figure(
        rows, ["truth", *methods], figure, title="pcseg eval: ground truth, " + ", ".join(methods)
    )
