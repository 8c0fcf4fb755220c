"""A picture of a case's true labels: front and side views, landmarks marked."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pcseg.errors import WriteError
from pcseg.io import atomic_path
from pcseg.parts import PALETTE, PART_NAMES

__all__ = ["draw_preview", "view_coordinates"]


def view_coordinates(points: np.ndarray, up: np.ndarray, forward: np.ndarray) -> dict:
    """Screen coordinates of ``points`` (n, 3) in the front and the side view.

    The front view is what a viewer facing the person sees (the person's left
    on the viewer's right); the side view looks at the person's left side.

    Returns
    -------
    views : dict of str to ((n, 2) float, (n,) float)
        ``"front"`` and ``"side"``: screen xy and depth towards the viewer.
    """
    up = np.asarray(up, dtype=np.float64)
    forward = np.asarray(forward, dtype=np.float64)
    left = np.cross(up, forward)
    p = np.asarray(points, dtype=np.float64)
    return {
        "front": (np.column_stack([p @ left, p @ up]), p @ forward),
        "side": (np.column_stack([-(p @ forward), p @ up]), p @ left),
    }


def draw_preview(case, path: str | Path, max_points: int = 40_000) -> Path:
    """Draw ``case``'s points coloured by true part, front and side, as a PNG.

    Parameters
    ----------
    case : SynthCase
    path : path-like
        Output ``.png`` (written atomically).
    max_points : int
        Draw at most this many points (an even subsample).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    meta = case.meta
    pts, labels = case.points, case.labels
    if len(pts) > max_points:
        step = int(np.ceil(len(pts) / max_points))
        pts, labels = pts[::step], labels[::step]
    views = view_coordinates(pts, meta["up_vector"], meta["forward_vector"])
    marks = np.array([case.landmarks[f"fp{i}"] for i in range(1, 14)])
    mark_views = view_coordinates(marks, meta["up_vector"], meta["forward_vector"])
    fig, axes = plt.subplots(1, 2, figsize=(10, 7), dpi=90)
    for ax, key in zip(axes, ("front", "side"), strict=True):
        xy, depth = views[key]
        order = np.argsort(depth)
        ax.scatter(
            xy[order, 0], xy[order, 1], s=0.6, c=PALETTE[labels[order]] / 255.0, linewidths=0
        )
        mxy, _ = mark_views[key]
        ax.scatter(mxy[:, 0], mxy[:, 1], s=18, c="k", marker="x")
        for i, (x, y) in enumerate(mxy, start=1):
            ax.annotate(f"fp{i}", (x, y), fontsize=6, xytext=(2, 2), textcoords="offset points")
        ax.set_aspect("equal")
        ax.set_title(f"{key} view")
        ax.set_xticks([])
        ax.set_yticks([])
    handles = [
        plt.Line2D([], [], marker="o", ls="", color=PALETTE[i] / 255.0, label=PART_NAMES[i])
        for i in range(12)
    ]
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=7, frameon=False)
    fig.suptitle(
        f"{meta['pose']}  seed {meta['seed']}  {meta['shape']['sex']}  "
        f"{meta['stature_m']:.2f} m  girth {meta['shape']['girth']:.2f}  "
        f"{meta['n_points']} points",
        fontsize=9,
    )
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png")
    except OSError as exc:
        raise WriteError(f"{path}: cannot write ({exc.strerror or exc})") from None
    finally:
        plt.close(fig)
    return path
