"""Validation of point arrays at the boundary, once, with messages that show what is wrong."""

from __future__ import annotations

import logging

import numpy as np

from .errors import InputError

__all__ = ["finite_point_mask", "MAX_NONFINITE_FRACTION"]

log = logging.getLogger(__name__)

#: above this share of NaN/inf points a scan is refused rather than cleaned.
MAX_NONFINITE_FRACTION = 0.05


def finite_point_mask(points: np.ndarray, min_points: int = 1, what: str = "points") -> np.ndarray:
    """Check a point array and say which points are usable.

    Non-finite points (NaN or inf in any coordinate) are dropped with a
    warning while they are few; the caller labels them background.

    Parameters
    ----------
    points : (n, 3) float
        Coordinates.
    min_points : int
        Fewest finite points the caller's method needs.
    what : str
        How to name the array in messages (e.g. the file name).

    Returns
    -------
    finite : (n,) bool
        True where all three coordinates are finite.

    Raises
    ------
    InputError
        Wrong shape, no points, too many non-finite points, fewer than
        ``min_points`` usable points, or all points identical.
    """
    points = np.asarray(points)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InputError(f"{what} should have shape (n, 3), shape is {points.shape}")
    n = len(points)
    if n == 0:
        raise InputError(f"{what}: the cloud is empty (no points)")
    finite = np.all(np.isfinite(points), axis=1)
    bad = int(n - finite.sum())
    if bad:
        if bad > MAX_NONFINITE_FRACTION * n:
            raise InputError(
                f"{what}: {bad} of {n} points have NaN or infinite coordinates "
                f"(more than {MAX_NONFINITE_FRACTION:.0%}); refusing to guess"
            )
        log.warning("%s: dropping %d of %d points with NaN or infinite coordinates", what, bad, n)
    usable = int(finite.sum())
    if usable < min_points:
        raise InputError(f"{what}: has {usable} usable points; at least {min_points} are needed")
    good = points[finite]
    if usable == 1:
        raise InputError(f"{what}: has a single usable point; there is no shape to segment")
    if np.all(np.ptp(good, axis=0) == 0):
        raise InputError(f"{what}: all {usable} points are identical; there is no shape to segment")
    return finite
