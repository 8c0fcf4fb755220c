"""Benchmark: HKS feature points from file to candidates, per stage, at 10k / 100k / 1M points.

Not a test: it prints figures. Each size runs in a fresh subprocess, so that
its peak resident memory (``ru_maxrss``) is its own. The scans are a
data_synth body surface (its mesh, sampled uniformly at the wanted count,
1 mm noise) standing on a floor disc (30% of the points) with 0.2% stray
outliers, in millimetres with +Y up, written as binary PLY: the units, the up
axis, the floor and the outliers must all be found.

With ``--accuracy N`` (default 100000) the normalised HKS computed on the
working subsample and carried to every body point is compared with the HKS
of the full-resolution cloud (all body points, same diffusion times, same
number of eigenpairs): median relative error per time.

Usage::

    .venv/bin/python benchmarks/bench_features.py [--sizes 10000 100000 1000000] [--accuracy 100000]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def make_scan(n: int, seed: int = 0, pose: str = "t_pose") -> tuple[np.ndarray, np.ndarray]:
    """A synthetic raw scan of ``n`` points (mm, +Y up) and its body mask."""
    from data_synth import generate_case

    case = generate_case(pose, seed)  # metres, +z up; we only use its surface mesh
    v, f = case.mesh_vertices, case.mesh_faces
    rng = np.random.default_rng(seed)
    n_floor = int(0.3 * n)
    n_out = int(0.002 * n)
    n_body = n - n_floor - n_out
    tri = v[f]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    pick = rng.choice(len(f), n_body, p=area / area.sum())
    r1, r2 = rng.random(n_body), rng.random(n_body)
    s = np.sqrt(r1)
    w = np.c_[1 - s, s * (1 - r2), s * r2]
    body = np.einsum("ni,nij->nj", w, tri[pick]) + rng.normal(0, 0.001, (n_body, 3))
    centre = body[:, :2].mean(axis=0)
    rad = 1.2 * np.sqrt(rng.random(n_floor))
    ang = rng.uniform(0, 2 * np.pi, n_floor)
    floor = np.c_[
        centre + np.c_[rad * np.cos(ang), rad * np.sin(ang)], rng.normal(0, 0.002, n_floor)
    ]
    floor[:, 2] += v[:, 2].min()
    out = rng.uniform(-2.5, 2.5, (n_out, 3)) + [centre[0], centre[1], 1.0]
    pts = np.vstack([body, floor, out])
    is_body = np.r_[np.ones(n_body, bool), np.zeros(n_floor + n_out, bool)]
    order = rng.permutation(len(pts))
    pts, is_body = pts[order], is_body[order]
    # millimetres, +Y up: (x, y, z) -> (x, z, -y)
    return np.c_[pts[:, 0], pts[:, 2], -pts[:, 1]] * 1000.0, is_body


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def child(path: str, accuracy: bool) -> dict:
    """Run one size in this process; return the figures."""
    from pcseg import io
    from pcseg.features import carry_to_input, detect_features
    from pcseg.hks import heat_kernel_signature, normalize_hks
    from pcseg.spectral import SpectralBasis

    base = _rss_mb()
    t0 = time.perf_counter()
    scan = io.read(path)
    t_read = time.perf_counter() - t0
    res = detect_features(scan.points)
    total = time.perf_counter() - t0
    out = {
        "n_points": int(len(scan.points)),
        "n_body": int(res.prepared.body_mask.sum()),
        "n_working": res.prepared.n_working,
        "n_candidates": int(len(res.candidates)),
        "units": res.prepared.units,
        "up": res.prepared.up_axis,
        "read_s": t_read,
        **{k: v for k, v in res.diagnostics["timings"].items() if k != "total_s"},
        "file_to_candidates_s": total,
        "peak_rss_mb": _rss_mb(),
        "rss_after_imports_mb": base,
    }
    if accuracy:
        prep = res.prepared
        body = np.flatnonzero(prep.body_mask)
        canon = prep.to_canonical(scan.points[body])
        uniq, inv = np.unique(canon, axis=0, return_inverse=True)
        t1 = time.perf_counter()
        full = SpectralBasis.from_points(uniq, n_eigs=len(res.basis.evals))
        out["full_res_basis_s"] = time.perf_counter() - t1
        times = res.times
        h_full = normalize_hks(
            heat_kernel_signature(full.evals, full.evecs, times), full.evals, times, full.area
        )
        h_full = h_full[inv.ravel()]
        h_work = carry_to_input(prep, res.hks, scan.points)[body]
        rel = np.abs(h_work - h_full) / h_full
        out["hks_median_rel_err_per_t"] = np.median(rel, axis=0).round(4).tolist()
        out["hks_median_rel_err"] = float(np.median(rel))
        out["hks_p95_rel_err"] = float(np.quantile(rel, 0.95))
        out["eigenvalue_rel_diff_max"] = float(
            np.max(np.abs(res.basis.evals[1:] - full.evals[1:]) / full.evals[1:])
        )
        out["peak_rss_with_full_res_mb"] = _rss_mb()
    return out


def _say(text: str) -> None:
    sys.stdout.write(text + "\n")


def _report(n: int, row: dict) -> None:
    _say(
        f"{n:>9,d} points  body {row['n_body']:>8,d}  working {row['n_working']:>6,d}  "
        f"candidates {row['n_candidates']:>3d}  ({row['units']}, up {row['up']})"
    )
    _say(
        "           read {read_s:6.2f} s  prepare {prepare_s:6.2f} s  "
        "laplacian {laplacian_s:6.2f} s  eigs {eigs_s:6.2f} s  hks {hks_s:5.3f} s  "
        "features {features_s:5.3f} s".format(**row)
    )
    _say(
        f"           file -> candidates {row['file_to_candidates_s']:6.2f} s   "
        f"peak RSS {row['peak_rss_mb']:7.0f} MB "
        f"(after imports {row['rss_after_imports_mb']:.0f} MB)"
    )
    if "hks_median_rel_err" in row:
        per_t = ", ".join(f"{100 * e:.2f}" for e in row["hks_median_rel_err_per_t"])
        _say(
            f"           vs full resolution ({row['n_body']:,d} body points, "
            f"basis {row['full_res_basis_s']:.1f} s): "
            f"HKS median rel. error {100 * row['hks_median_rel_err']:.2f}% (per t: {per_t} %), "
            f"p95 {100 * row['hks_p95_rel_err']:.1f}%, "
            f"eigenvalues within {100 * row['eigenvalue_rel_diff_max']:.1f}%"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    ap.add_argument(
        "--accuracy",
        type=int,
        default=100_000,
        help="size at which to compare with full resolution (0: skip)",
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--pose", default="t_pose")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--with-accuracy", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        sys.stdout.write(json.dumps(child(args.child, args.with_accuracy)) + "\n")
        return 0

    from pcseg import io

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            pts, _ = make_scan(n, args.seed, args.pose)
            path = Path(tmp) / f"scan_{n}.ply"
            io.write_scan(path, io.Scan(points=pts))
            cmd = [sys.executable, __file__, "--child", str(path)]
            if n == args.accuracy:
                cmd.append("--with-accuracy")
            proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ})
            if proc.returncode != 0:
                sys.stderr.write(proc.stderr)
                return 1
            row = json.loads(proc.stdout.strip().splitlines()[-1])
            rows.append(row)
            _report(n, row)
            sys.stdout.flush()
    _say(f"load average at the end: {os.getloadavg()[0]:.2f} (2 cores)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
