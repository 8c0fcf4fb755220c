"""Level sets of a geodesic distance: the rings that describe a limb.

Seen from the tip of a limb, the level sets of geodesic distance are rings
around the limb; their centres trace its axis, their radii its thickness. The
ring radius jumps where the wavefront spills onto the torso (the limb's root),
and the axis bends at the elbow or knee. Pure numpy on working points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Rings", "level_set_rings", "bend_angles", "first_jump", "spreading_onset"]


@dataclass
class Rings:
    """Level-set rings of a distance field, ``step`` apart.

    Attributes
    ----------
    distance : (b,) float
        Distance at the middle of each ring.
    centres : (b, 3) float
        Centroid of each ring's points (NaN for an empty ring).
    radii : (b,) float
        Mean distance of a ring's points to its centroid (NaN when empty).
    counts : (b,) int
        Points per ring.
    bins : (w,) int
        Ring index of every point; -1 beyond the last ring or unreachable.
    """

    distance: np.ndarray
    centres: np.ndarray
    radii: np.ndarray
    counts: np.ndarray
    bins: np.ndarray

    def members(self, i: int) -> np.ndarray:
        """Indices of the points of ring ``i``."""
        return np.flatnonzero(self.bins == i)


def level_set_rings(
    points: np.ndarray, distance: np.ndarray, step: float, max_distance: float
) -> Rings:
    """Cut a distance field into rings.

    Parameters
    ----------
    points : (w, 3) float
    distance : (w,) float
        Geodesic distance from the tip (inf where unreachable).
    step : float
        Ring width, in the points' units.
    max_distance : float
        Rings cover ``[0, max_distance)``.

    Returns
    -------
    rings : Rings
    """
    n_bins = max(1, int(np.ceil(max_distance / step)))
    bins = np.floor(distance / step)
    bins = np.where(np.isfinite(bins) & (bins < n_bins), bins, -1).astype(np.int64)
    inside = bins >= 0
    counts = np.bincount(bins[inside], minlength=n_bins)
    sums = np.zeros((n_bins, 3))
    np.add.at(sums, bins[inside], points[inside])
    with np.errstate(invalid="ignore", divide="ignore"):
        centres = sums / counts[:, None]
    offsets = np.linalg.norm(points[inside] - centres[bins[inside]], axis=1)
    radius_sum = np.bincount(bins[inside], weights=offsets, minlength=n_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        radii = np.where(counts > 0, radius_sum / np.maximum(counts, 1), np.nan)
    centres[counts == 0] = np.nan
    return Rings((np.arange(n_bins) + 0.5) * step, centres, radii, counts, bins)


def bend_angles(centres: np.ndarray, span: int) -> np.ndarray:
    """Turning angle of a polyline at each vertex, over ``span`` vertices either side.

    Parameters
    ----------
    centres : (b, 3) float
        Axis points (NaN rows are treated as missing).
    span : int
        Vertices on each side used for the incoming and outgoing directions.

    Returns
    -------
    angles : (b,) float
        Radians in [0, pi]; NaN where either side is missing.
    """
    b = len(centres)
    angles = np.full(b, np.nan)
    for i in range(span, b - span):
        before = centres[i] - centres[i - span]
        after = centres[i + span] - centres[i]
        nb, na = np.linalg.norm(before), np.linalg.norm(after)
        if not (np.isfinite(nb) and np.isfinite(na)) or nb == 0 or na == 0:
            continue
        angles[i] = np.arccos(np.clip(before @ after / (nb * na), -1.0, 1.0))
    return angles


def first_jump(radii: np.ndarray, start: int, ratio: float, sustain: int = 2) -> int | None:
    """First ring from ``start`` on whose radius exceeds ``ratio`` times the limb's so far.

    The limb's radius is the running median of the rings before (from ring 1
    on, skipping the tip itself). The jump must hold for ``sustain`` rings.

    Parameters
    ----------
    radii : (b,) float
    start : int
        First ring allowed to be the jump.
    ratio : float
        How much thicker than the limb counts as the torso.
    sustain : int
        Consecutive rings that must exceed the threshold.

    Returns
    -------
    index : int or None
        The ring index of the jump, None when there is none.
    """
    for i in range(max(start, 2), len(radii) - sustain + 1):
        before = radii[1:i]
        before = before[np.isfinite(before)]
        if len(before) == 0:
            continue
        limb = np.median(before[-10:])
        window = radii[i : i + sustain]
        if np.all(np.isfinite(window)) and np.all(window > ratio * limb):
            return i
    return None


def spreading_onset(
    radii: np.ndarray,
    step: float,
    start: int,
    slope: float = 0.3,
    half_width: int = 2,
    sustain: int = 3,
    relapse: float | None = None,
    relapse_span: int = 10,
) -> int | None:
    """First ring from ``start`` on where the rings start spreading like a disc.

    Along a limb the ring radius barely changes with distance; once the
    wavefront spills onto the torso it grows about as fast as the distance
    itself. The onset is the first ring whose radius slope (a central
    difference over ``half_width`` rings each side) exceeds ``slope`` for
    ``sustain`` rings in a row.

    Parameters
    ----------
    radii : (b,) float
        Ring radii (NaN for empty rings).
    step : float
        Ring width, same units as ``radii``.
    start : int
        First ring allowed.
    slope : float
        Radius growth per unit distance that counts as spreading.
    half_width : int
    sustain : int
    relapse : float, optional
        A spreading whose radius falls back below ``relapse`` times its peak
        within ``relapse_span`` rings of the onset is a bent joint (the
        wavefront rounding a knee or elbow), not the torso: the search goes on
        past it.
    relapse_span : int

    Returns
    -------
    index : int or None
    """
    r = np.asarray(radii, dtype=float)
    b = len(r)
    grow = np.full(b, np.nan)
    h = half_width
    grow[h : b - h] = (r[2 * h :] - r[: b - 2 * h]) / (2 * h * step)
    run = 0
    for i in range(max(start, h), b - h):
        run = run + 1 if np.isfinite(grow[i]) and grow[i] > slope else 0
        if run == sustain:
            onset = i - sustain + 1
            if relapse is None or not _relapses(r[onset : onset + relapse_span], relapse):
                return onset
            run = 0
    return None


def _relapses(radii: np.ndarray, ratio: float) -> bool:
    """Whether the radius falls below ``ratio`` times its peak after the peak."""
    if not np.any(np.isfinite(radii)):
        return False
    peak = int(np.nanargmax(radii))
    after = radii[peak:]
    after = after[np.isfinite(after)]
    return bool(len(after) and after.min() < ratio * radii[peak])
