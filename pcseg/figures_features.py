"""The paper's Figures 2, 3 and 5 for one scan, from a :class:`~pcseg.features.FeatureResult`.

- Figure 2: HKS against diffusion time t at four points (log-log), with the
  four points shown on the body;
- Figure 3: the feature points of a single t, for a small and a large t
  (the body coloured by that HKS);
- Figure 5: the union over all t (small dots) and the merged candidates
  (large markers) for l = 20, 50 and 100.

Drawing only: matplotlib's object API (no pyplot, no global backend), the
file written atomically.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .features import (
    FeatureResult,
    dhks_score,
    feature_points,
    knn_neighbours,
    local_maxima,
    surface_graph,
    top_points,
)
from .hks import heat_kernel_signature, normalize_hks
from .io import atomic_path

__all__ = ["features_figure", "front_view"]


def front_view(points: np.ndarray) -> np.ndarray:
    """Project canonical points (+z up) onto the vertical plane of widest spread.

    Parameters
    ----------
    points : (w, 3) float

    Returns
    -------
    uv : (w, 2) float
        Horizontal coordinate along the principal horizontal direction, and z.
    """
    xy = points[:, :2] - points[:, :2].mean(axis=0)
    _, vecs = np.linalg.eigh(xy.T @ xy)
    u = vecs[:, -1]
    if u[np.argmax(np.abs(u))] < 0:
        u = -u
    return np.c_[xy @ u, points[:, 2]]


def _body(ax, uv, colour=None, cmap="inferno"):
    if colour is None:
        ax.scatter(uv[:, 0], uv[:, 1], s=1.0, c="0.75", linewidths=0)
    else:
        lo, hi = np.quantile(colour, [0.02, 0.98])
        ax.scatter(uv[:, 0], uv[:, 1], s=1.0, c=colour, cmap=cmap, vmin=lo, vmax=hi, linewidths=0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def features_figure(
    result: FeatureResult, path: str | os.PathLike, *, l_values=(20, 50, 100), seed: int = 0
) -> Path:
    """Draw Figures 2, 3 and 5 of the paper for one scan.

    Parameters
    ----------
    result : FeatureResult
        From :func:`pcseg.features.detect_features`.
    path : path-like
        PNG to write.
    l_values : sequence of int
        The l of the three Figure 5 panels.
    seed : int
        Picks the random one of the four Figure 2 points.

    Returns
    -------
    path : Path
    """
    from matplotlib.figure import Figure

    prep, basis = result.prepared, result.basis
    pts = prep.working_points
    uv = front_view(pts)
    k = int(result.diagnostics.get("k", 5))
    radius = float(result.diagnostics["merge_radius_m"])
    graph = surface_graph(pts, basis.L)
    nb = knn_neighbours(pts, k)

    fig = Figure(figsize=(16, 8.5), dpi=110)
    axes = fig.subplots(2, 4)

    # -- Figure 2: HKS against t at four points
    dense_t = np.geomspace(result.times[0], result.times[-1] * 4, 48)
    dense = normalize_hks(
        heat_kernel_signature(basis.evals, basis.evecs, dense_t), basis.evals, dense_t, basis.area
    )
    mid = result.hks.shape[1] // 2
    rng = np.random.default_rng(seed)
    four = [
        ("strongest candidate", int(result.candidates[0])),
        ("second candidate", int(result.candidates[min(1, len(result.candidates) - 1)])),
        ("lowest HKS (mid t)", int(np.argmin(result.hks[:, mid]))),
        ("random point", int(rng.integers(len(pts)))),
    ]
    colours = ["tab:red", "tab:orange", "tab:blue", "tab:green"]
    ax = axes[0, 0]
    for (name, i), col in zip(four, colours, strict=True):
        ax.loglog(dense_t, dense[i], color=col, label=name)
    for t in result.times:
        ax.axvline(t, color="0.85", lw=0.6, zorder=0)
    ax.set_xlabel("diffusion time t (m$^2$)")
    ax.set_ylabel("normalised HKS")
    ax.set_title("Fig. 2: HKS against t at four points")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    _body(ax, uv)
    for (_, i), col in zip(four, colours, strict=True):
        ax.scatter(*uv[i], s=60, c=col, edgecolors="k", zorder=3)
    ax.set_title("the four points")

    # -- Figure 3: feature points of one t, small and large
    p = dhks_score(result.hks, nb)
    eligible = local_maxima(result.hks, graph)
    top = top_points(p, int(result.diagnostics.get("l", 50)), eligible)
    for ax, ti in ((axes[0, 2], 0), (axes[0, 3], len(result.times) - 3)):
        ti = max(0, min(ti, len(result.times) - 1))
        _body(ax, uv, result.hks[:, ti])
        sel = top[ti]
        ax.scatter(uv[sel, 0], uv[sel, 1], s=25, c="tab:cyan", edgecolors="k", zorder=3)
        ax.set_title(f"Fig. 3: t = {result.times[ti]:.3g} m$^2$, k = {k}: {len(sel)} points")

    # -- Figure 5: union and merged candidates for several l
    for ax, lv in zip(axes[1, :3], l_values, strict=False):
        union = np.unique(np.concatenate(top_points(p, int(lv), eligible)))
        cand, _, _ = feature_points(
            pts, result.hks, k=k, l=int(lv), graph=graph, merge_radius=radius, neighbours=nb
        )
        _body(ax, uv)
        ax.scatter(uv[union, 0], uv[union, 1], s=6, c="tab:blue", linewidths=0, zorder=2)
        ax.scatter(uv[cand, 0], uv[cand, 1], s=50, c="tab:red", edgecolors="k", zorder=3)
        ax.set_title(f"Fig. 5: l = {lv}: union {len(union)}, merged {len(cand)}")

    ax = axes[1, 3]
    _body(ax, uv)
    c = result.candidates
    ax.scatter(uv[c, 0], uv[c, 1], s=50, c="tab:red", edgecolors="k", zorder=3)
    for rank, i in enumerate(c[:15]):
        ax.annotate(str(rank), uv[i], xytext=(4, 4), textcoords="offset points", fontsize=7)
    ax.set_title(f"candidates by strength ({len(c)})")
    fig.suptitle(
        f"HKS feature points: {prep.n_input} points, {prep.n_working} working, "
        f"{len(basis.evals)} eigenpairs, {len(result.times)} times"
    )
    fig.tight_layout()
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    return path
