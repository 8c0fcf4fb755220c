"""``pcseg info FILE``: what is in a scan file."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .. import io
from ..checks import finite_point_mask
from ..frame import guess_units, guess_up_axis, robust_extent
from ..parts import PART_NAMES

_NO_UNITS = "unknown (body size implausible in m, cm, mm)"


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="a scan: PLY, PCD, XYZ/PTS/TXT, OBJ, STL or OFF")
    parser.add_argument("--json", action="store_true", help="print the description as JSON")


def describe(scan: io.Scan) -> dict:
    """Summarise a scan as a JSON-ready dict."""
    finite = finite_point_mask(scan.points, min_points=1, what=str(scan.path))
    pts = scan.points[finite]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    summary = {
        "file": str(scan.path),
        "points": scan.n_points,
        "nonfinite_points": int((~finite).sum()),
        "faces": int(len(scan.faces)) if scan.faces is not None else 0,
        "normals": scan.normals is not None,
        "colors": scan.colors is not None,
        "bbox_min": lo.tolist(),
        "bbox_max": hi.tolist(),
        "extent": (hi - lo).tolist(),
        "guessed_units": guess_units(pts),
        "guessed_up_axis": guess_up_axis(pts),
        "trimmed_extent": robust_extent(pts).tolist(),
    }
    if scan.labels is not None:
        ids, counts = np.unique(scan.labels, return_counts=True)
        summary["label_kind"] = scan.label_kind
        summary["labels"] = {int(i): int(c) for i, c in zip(ids, counts, strict=True)}
    return summary


def run(args: argparse.Namespace) -> int:
    summary = describe(io.read(args.file))
    if args.json:
        sys.stdout.write(json.dumps(summary, indent=2) + "\n")
        return 0
    fmt = lambda v: "[" + ", ".join(f"{x:.4g}" for x in v) + "]"  # noqa: E731
    lines = [
        f"file          {summary['file']}",
        f"points        {summary['points']}"
        + (f" ({summary['nonfinite_points']} with NaN/inf)" if summary["nonfinite_points"] else ""),
        f"faces         {summary['faces']}",
        f"normals       {'yes' if summary['normals'] else 'no'}",
        f"colours       {'yes' if summary['colors'] else 'no'}",
        f"bbox min      {fmt(summary['bbox_min'])}",
        f"bbox max      {fmt(summary['bbox_max'])}",
        f"extent        {fmt(summary['extent'])}",
        f"units (guess) {summary['guessed_units'] or _NO_UNITS}",
        f"up (guess)    {summary['guessed_up_axis']}",
    ]
    if "labels" in summary:
        lines.append(f"labels        {summary['label_kind'] or 'unknown kind'}")
        for lid, count in summary["labels"].items():
            name = PART_NAMES.get(lid, "?") if summary["label_kind"] != "clusters" else "cluster"
            lines.append(f"  {lid:>3} {name:<16} {count}")
    sys.stdout.write("\n".join(lines) + "\n")
    return 0
