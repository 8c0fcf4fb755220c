"""Guessing a scan's units and up axis from its geometry alone.

Scanners write metres, centimetres or millimetres, Z-up or Y-up; nothing in
the file says which. A person is 1-2.2 m tall (less when sitting or
squatting), which pins the units; the up axis is the coordinate axis along
which the body is longest; when two are close (a T-pose is about as wide as
it is tall) the one along which the surface spreads most, then the
conventional Z, then Y. ``perpendicular_unit`` gives the body frame's
directions normal to an axis (the person's left across the torso axis).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "UNIT_SCALES",
    "elevation",
    "guess_units",
    "guess_up_axis",
    "perpendicular_unit",
    "robust_extent",
    "up_rotation",
]

#: unit name -> metres per unit.
UNIT_SCALES: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}

#: plausible body extents in metres (a squatting child to a tall adult in a T-pose).
_BODY_EXTENT_M = (0.5, 2.8)

_AXES = "xyz"


def robust_extent(points: np.ndarray, trim: float = 0.005) -> np.ndarray:
    """Extent along each axis, ignoring the outermost ``trim`` share of points on each side.

    Parameters
    ----------
    points : (n, 3) float
    trim : float
        Fraction cut at each end before measuring.

    Returns
    -------
    extent : (3,) float
        Trimmed range along x, y, z, in the points' units.
    """
    lo, hi = np.quantile(points, [trim, 1.0 - trim], axis=0)
    return hi - lo


def guess_units(points: np.ndarray) -> str | None:
    """Guess whether coordinates are metres, centimetres or millimetres.

    Parameters
    ----------
    points : (n, 3) float
        Finite coordinates of a scanned person.

    Returns
    -------
    units : {"m", "cm", "mm"} or None
        None when no unit makes the body a plausible size.
    """
    size = float(np.max(robust_extent(points)))
    for name in ("m", "cm", "mm"):
        metres = size * UNIT_SCALES[name]
        if _BODY_EXTENT_M[0] <= metres <= _BODY_EXTENT_M[1]:
            return name
    return None


def guess_up_axis(points: np.ndarray, tolerance: float = 0.15) -> str:
    """Guess the up axis as the axis of the largest trimmed extent.

    When two or three axes are within ``tolerance`` of the longest (a T-pose
    is about as wide as it is tall), the one along which the points spread
    most (standard deviation) wins: the arms of a T-pose are a small share of
    the surface, while torso and legs spread along the vertical. Only when
    the spreads, too, are within 5% of each other does the order z, y, x
    decide.

    Parameters
    ----------
    points : (n, 3) float
        Finite coordinates (a roughly uniform sample of the surface spreads
        like its area).
    tolerance : float
        Axes within this relative margin of the longest extent are candidates.

    Returns
    -------
    axis : {"x", "y", "z"}
    """
    extent = robust_extent(points)
    longest = extent.max()
    tied = [a for a in ("z", "y", "x") if extent[_AXES.index(a)] >= (1.0 - tolerance) * longest]
    if len(tied) == 1:
        return tied[0]
    spread = np.std(points, axis=0)
    widest = max(spread[_AXES.index(a)] for a in tied)
    for axis in tied:  # in z, y, x order
        if spread[_AXES.index(axis)] >= 0.95 * widest:
            return axis
    return tied[0]  # unreachable


def up_rotation(up: str) -> np.ndarray:
    """Proper rotation taking the given input axis to +z.

    The other two axes follow cyclically (up ``y``: x' = z, y' = x, z' = y),
    and a negative axis (``"-y"``) adds a half turn about the new x axis.

    Parameters
    ----------
    up : {"x", "y", "z", "-x", "-y", "-z"}

    Returns
    -------
    rotation : (3, 3) float
        ``canonical = points @ rotation.T`` has +z up; det is +1.
    """
    text = up.strip().lower().lstrip("+")
    negative = text.startswith("-")
    axis = text.lstrip("-")
    if axis not in _AXES:
        raise ValueError(f"up axis should be x, y or z (optionally with a sign), got {up!r}")
    a = _AXES.index(axis)
    rotation = np.zeros((3, 3))
    for row in range(3):  # canonical axis `row` takes input axis (a + 1 + row) % 3
        rotation[row, (a + 1 + row) % 3] = 1.0
    if negative:
        rotation = np.diag([1.0, -1.0, -1.0]) @ rotation
    return rotation


def perpendicular_unit(vector: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The direction of ``vector``'s part normal to ``axis``.

    Parameters
    ----------
    vector, axis : (3,) float
        ``axis`` need not be unit.

    Returns
    -------
    direction : (3,) float
        Unit; zeros when ``vector`` lies along ``axis``.
    """
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    flat = np.asarray(vector, dtype=float) - (vector @ axis) * axis
    size = float(np.linalg.norm(flat))
    return flat / size if size > 1e-9 else np.zeros(3)


def elevation(vector: np.ndarray, axis: np.ndarray) -> float:
    """The angle of ``vector`` above the plane normal to ``axis``, radians.

    Parameters
    ----------
    vector, axis : (3,) float
        ``axis`` need not be unit.

    Returns
    -------
    angle : float
        In [-pi/2, pi/2]; positive along ``axis``, 0 for a zero ``vector``.
    """
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    vector = np.asarray(vector, dtype=float)
    return float(np.arcsin(np.clip(vector @ axis / max(np.linalg.norm(vector), 1e-9), -1, 1)))
