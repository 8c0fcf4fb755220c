"""Benchmark: ``pcseg segment`` end to end (file in, labelled file out), per stage.

Not a test: it prints figures. Each size runs in a fresh subprocess, so its
peak resident memory is its own. The scans are those of
``bench_features.py``: a data_synth body surface sampled at the wanted count,
standing on a floor disc, with stray outliers, in millimetres with +Y up.

Usage::

    .venv/bin/python benchmarks/bench_segment.py [--sizes 10000 100000]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def run_one(n: int) -> dict:
    """Time one size in this process; returns the figures."""
    sys.path.insert(0, str(HERE))
    from bench_features import make_scan

    from pcseg import io
    from pcseg.segmenter import Segmenter

    points, _ = make_scan(n)
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "scan.ply", Path(tmp) / "out.ply"
        io.write_scan(src, io.Scan(points=points))
        t0 = time.perf_counter()
        scan = io.read(src)
        t1 = time.perf_counter()
        model = Segmenter().fit(scan.points, scan.faces)
        t2 = time.perf_counter()
        io.write_labelled(dst, scan, model.labels_)
        t3 = time.perf_counter()
    timings = model.diagnostics_["timings"]
    feats = model.diagnostics_["features"]["timings"]
    return {
        "points": n,
        "read_s": t1 - t0,
        "prepare_s": feats.get("prepare_s"),
        "laplacian_s": feats.get("laplacian_s"),
        "eigs_s": feats.get("eigs_s"),
        "hks_and_candidates_s": feats.get("hks_s", 0) + feats.get("features_s", 0),
        "landmarks_and_peeling_s": timings["segment_s"],
        "write_s": t3 - t2,
        "total_s": t3 - t0,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000])
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        sys.stdout.write(json.dumps(run_one(args.one)) + "\n")
        return
    rows = []
    for n in args.sizes:
        out = subprocess.run(
            [sys.executable, __file__, "--one", str(n)], check=True, capture_output=True, text=True
        )
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    keys = [k for k in rows[0] if k != "points"]
    sys.stdout.write("| stage | " + " | ".join(f"{r['points']:,} pts" for r in rows) + " |\n")
    sys.stdout.write("|---|" + "---|" * len(rows) + "\n")
    for k in keys:
        cells = [f"{r[k]:.2f}" if isinstance(r[k], float) else str(r[k]) for r in rows]
        sys.stdout.write(f"| {k} | " + " | ".join(cells) + " |\n")


if __name__ == "__main__":
    main()
