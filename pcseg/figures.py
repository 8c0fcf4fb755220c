"""Static pictures of labelled scans (matplotlib, written to PNG).

:func:`body_view_frame` and :func:`project` are pure numpy; the drawing
functions take a matplotlib ``Axes`` or a path and never show a window.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .parts import PALETTE, PART_NAMES, label_colors

__all__ = [
    "body_view_frame",
    "project",
    "draw_labels",
    "comparison_figure",
    "segmentation_report",
    "legend_handles",
]

_AXES = {"x": 0, "y": 1, "z": 2}


def body_view_frame(
    points: np.ndarray, up: str | np.ndarray = "z", left: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An orthonormal (up, left, front) frame of a body, for drawing.

    Parameters
    ----------
    points : (n, 3) float
        Body points.
    up : {"x", "y", "z"} or (3,) float
        The up direction.
    left : (3,) float, optional
        A vector towards the person's left (e.g. left minus right underarm);
        without it the widest horizontal direction is used (sign arbitrary).

    Returns
    -------
    up, left, front : (3,) float
        Unit vectors; ``front = left x up`` points where the person faces.
    """
    if isinstance(up, str):
        u = np.zeros(3)
        u[_AXES[up]] = 1.0
    else:
        u = np.asarray(up, dtype=np.float64) / np.linalg.norm(up)
    if left is None:
        centred = points - points.mean(axis=0)
        flat = centred - np.outer(centred @ u, u)
        _, _, vt = np.linalg.svd(flat[:: max(1, len(flat) // 5000)], full_matrices=False)
        left = vt[0]
    lv = np.asarray(left, dtype=np.float64)
    lv = lv - (lv @ u) * u
    lv /= np.linalg.norm(lv)
    front = np.cross(lv, u)
    return u, lv, front


def project(points: np.ndarray, frame, view: str = "front") -> tuple[np.ndarray, np.ndarray]:
    """Project points for a front or side picture.

    Parameters
    ----------
    points : (n, 3) float
    frame : tuple of (3,) float
        ``(up, left, front)`` from :func:`body_view_frame`.
    view : {"front", "side"}
        ``front``: seen from in front (the person's left on the picture's
        right); ``side``: seen from the person's left.

    Returns
    -------
    xy : (n, 2) float
        Picture coordinates.
    depth : (n,) float
        Larger is nearer the viewer.
    """
    up, left, front = frame
    if view == "front":
        return np.column_stack([points @ left, points @ up]), points @ front
    if view == "side":
        return np.column_stack([-(points @ front), points @ up]), points @ left
    raise ValueError(f"view should be 'front' or 'side', is {view!r}")


def draw_labels(
    ax,
    points: np.ndarray,
    labels: np.ndarray,
    frame,
    view: str = "front",
    max_points: int = 20000,
    size: float = 0.6,
    title: str | None = None,
) -> None:
    """Scatter a labelled cloud on ``ax`` in the part palette, nearest points on top."""
    keep = np.all(np.isfinite(points), axis=1)
    idx = np.flatnonzero(keep)
    if len(idx) > max_points:
        idx = idx[np.linspace(0, len(idx) - 1, max_points).astype(int)]
    xy, depth = project(points[idx], frame, view)
    order = np.argsort(depth)
    colors = label_colors(labels[idx][order]) / 255.0
    ax.scatter(xy[order, 0], xy[order, 1], c=colors, s=size, linewidths=0, marker=".")
    ax.set_aspect("equal")
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=8)


def legend_handles():
    """Patches naming each body part in its palette colour, for ``fig.legend``."""
    from matplotlib.patches import Patch

    return [Patch(color=PALETTE[i] / 255.0, label=f"{i} {PART_NAMES[i]}") for i in range(12)]


def comparison_figure(
    rows: Sequence[dict], columns: Sequence[str], path: str | Path, title: str | None = None
) -> Path:
    """The paper's Figures 9 and 10 side by side: one row per posture, one column per labelling.

    Parameters
    ----------
    rows : sequence of dict
        Each: ``{"label": str, "points": (n, 3), "frame": (up, left, front),
        "labels": {column: (n,) int}, "captions": {column: str}}``.
    columns : sequence of str
        Column names, in order (e.g. ``["truth", "kmeans", "segment"]``).
    path : path
        PNG to write (atomically).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n_rows, n_cols = len(rows), len(columns)
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(2.2 * n_cols, 2.6 * n_rows), squeeze=False)
    for r, row in enumerate(rows):
        for c, column in enumerate(columns):
            ax = axes[r, c]
            labels = row["labels"].get(column)
            if labels is None:
                ax.set_axis_off()
                ax.text(0.5, 0.5, "n/a", ha="center", va="center", transform=ax.transAxes)
                continue
            caption = row.get("captions", {}).get(column, "")
            draw_labels(
                ax,
                row["points"],
                labels,
                row["frame"],
                "front",
                title=f"{column}\n{caption}" if r == 0 else caption,
            )
        axes[r, 0].text(
            -0.08,
            0.5,
            row["label"],
            rotation=90,
            ha="right",
            va="center",
            transform=axes[r, 0].transAxes,
            fontsize=9,
        )
    return _finish(fig, path, legend_handles(), 6, title, rect=(0.03, 0.04, 1, 0.97))


def segmentation_report(
    points: np.ndarray,
    labels: np.ndarray,
    landmarks: dict[str, np.ndarray],
    frame,
    path: str | Path,
    title: str | None = None,
    candidates: np.ndarray | None = None,
) -> Path:
    """A result seen from the front and the side, landmarks marked and named.

    Parameters
    ----------
    points : (n, 3) float
        The scan.
    labels : (n,) int
        Part id per point.
    landmarks : dict of str to (3,) float
        ``fp1`` ... ``fp13``.
    frame : tuple of (3,) float
        ``(up, left, front)`` from :func:`body_view_frame`.
    path : path
        PNG to write (atomically).
    title : str, optional
    candidates : (c, 3) float, optional
        HKS feature points, drawn as small black dots.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .parts import LANDMARK_NAMES

    fig, axes = plt.subplots(1, 2, figsize=(9, 7))
    for ax, view in zip(axes, ("front", "side"), strict=True):
        draw_labels(
            ax, points, labels, frame, view, max_points=40000, size=1.0, title=f"{view} view"
        )
        if candidates is not None and len(candidates):
            xy, _ = project(np.asarray(candidates), frame, view)
            ax.scatter(xy[:, 0], xy[:, 1], s=6, c="black", marker=".", linewidths=0)
        for key, xyz in landmarks.items():
            xy, _ = project(np.asarray(xyz)[None], frame, view)
            ax.scatter(
                xy[:, 0],
                xy[:, 1],
                s=40,
                facecolors="white",
                edgecolors="black",
                linewidths=1.2,
                zorder=5,
            )
            if view == "front":
                ax.annotate(
                    f"{key} {LANDMARK_NAMES[key]}",
                    xy[0],
                    xytext=(5, 3),
                    textcoords="offset points",
                    fontsize=6.5,
                    zorder=6,
                )
    return _finish(fig, path, legend_handles()[1:], 4, title, rect=(0, 0.08, 1, 0.96))


def _finish(fig, path, handles, ncol: int, title: str | None, rect: tuple) -> Path:
    """Legend, title and layout, then write the figure as PNG atomically and close it."""
    import matplotlib.pyplot as plt

    from .io import atomic_path

    fig.legend(handles=handles, loc="lower center", ncol=ncol, fontsize=7, frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=rect if title else (*rect[:3], 1))
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return path
