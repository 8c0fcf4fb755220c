"""Point colours for the viewer's modes: parts, HKS at one scale, the file's own.

Pure numpy: labels or values in, ``(n, 3)`` uint8 RGB out.
"""

from __future__ import annotations

import numpy as np

from pcseg.parts import BACKGROUND, PALETTE, label_colors

__all__ = [
    "BACKGROUND_RGB",
    "TEXT_RGB",
    "PANEL_RGB",
    "MARKER_RGB",
    "PENDING_RGB",
    "UNLABELLED_RGB",
    "part_colours",
    "value_colours",
    "colormap",
]

#: window background: a dark slate that is in no palette entry (checked in tests).
BACKGROUND_RGB = np.array([28, 30, 44], dtype=np.uint8)
#: overlay text, panel fill and landmark marker colours (none in the palette).
TEXT_RGB = np.array([255, 255, 255], dtype=np.uint8)
PANEL_RGB = np.array([8, 8, 12], dtype=np.uint8)
MARKER_RGB = np.array([255, 255, 255], dtype=np.uint8)
#: a landmark not set yet, in the pick window's checklist.
PENDING_RGB = np.array([84, 88, 110], dtype=np.uint8)
#: points of a file with neither labels nor colours.
UNLABELLED_RGB = np.array([200, 200, 200], dtype=np.uint8)


def part_colours(labels: np.ndarray | None, n: int) -> np.ndarray:
    """Palette colour per point.

    Parameters
    ----------
    labels : (n,) int or None
        Part (or cluster) ids; None gives every point one neutral colour.
    n : int
        Number of points.

    Returns
    -------
    colors : (n, 3) uint8
    """
    if labels is None:
        return np.broadcast_to(UNLABELLED_RGB, (n, 3)).copy()
    return label_colors(labels)


def colormap(values: np.ndarray) -> np.ndarray:
    """Viridis colours of values in [0, 1].

    Parameters
    ----------
    values : (n,) float

    Returns
    -------
    colors : (n, 3) uint8
    """
    from matplotlib import colormaps

    rgba = colormaps["viridis"](np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0))
    return np.round(rgba[:, :3] * 255).astype(np.uint8)


def value_colours(values: np.ndarray) -> np.ndarray:
    """Colour a per-point scalar (an HKS column) over its 1st-99th percentile range.

    Parameters
    ----------
    values : (n,) float
        NaN marks points without a value (background); they get the palette's
        background grey.

    Returns
    -------
    colors : (n, 3) uint8
    """
    values = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(values)
    colors = np.broadcast_to(PALETTE[BACKGROUND], (len(values), 3)).copy()
    if finite.any():
        lo, hi = np.quantile(values[finite], [0.01, 0.99])
        scaled = (values[finite] - lo) / (hi - lo) if hi > lo else np.full(finite.sum(), 0.5)
        colors[finite] = colormap(scaled)
    return colors
