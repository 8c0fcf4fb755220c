"""Scan preparation: from a raw scan to a clean working subsample of the body.

The paper starts from clean TOSCA meshes; a scanner gives more: floor points,
stray outliers, small separate clusters, duplicate points, any units and any
up axis. :func:`prepare_scan` finds the body and chooses the *working
resolution*, a subsample of the body sized by point count (never by units),
on which the spectral work runs, with a mapping back to every input point.

Every step is scale-free: distances are measured in voxel sizes chosen from
point counts, so the same scan in metres or millimetres, shuffled, translated
or with its axes permuted gives the same body and the same working points.

Steps, in order:

1. drop non-finite points (:func:`pcseg.checks.finite_point_mask`);
2. bin the points on a *cleaning grid* of about ``clean_points`` voxels and
   work on one representative per voxel;
3. find a floor: a dense thin slab at one end of a coordinate axis, much wider
   than it is thick; its normal gives the up axis and its points are dropped;
4. split the representatives into connected components (voxel adjacency) and
   keep the large ones: stray outliers and small separate clusters go;
5. guess units (body height) and the up axis when not given;
6. build the canonical frame (metres, +z up, origin under the body centre at
   the lowest body point) and bin the body on a *working grid* of about
   ``target_points`` voxels, one input point per voxel (duplicates merge);
7. map every body input point to its nearest working point.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .checks import finite_point_mask
from .errors import InputError
from .frame import UNIT_SCALES, guess_units, guess_up_axis, up_rotation

__all__ = ["PreparedScan", "prepare_scan", "voxel_representatives", "DEFAULT_TARGET_POINTS"]

log = logging.getLogger(__name__)

#: default size of the working subsample (see notes/features.md for the measurements).
DEFAULT_TARGET_POINTS = 6000

#: default size of the cleaning grid (floor, outliers, clusters are found on it).
DEFAULT_CLEAN_POINTS = 40000

#: a working set smaller than this cannot carry a useful spectrum.
MIN_WORKING_POINTS = 200

_AXES = "xyz"


@dataclass
class PreparedScan:
    """A scan split into body and background, with a working subsample of the body.

    Attributes
    ----------
    body_mask : (n,) bool
        True for body points; False for floor, outliers, small clusters and
        non-finite points (they get label 0).
    working_index : (w,) int
        Indices into the input points of the working subsample.
    input_to_working : (n,) int
        For every body input point the index (into ``working_index``) of its
        nearest working point; -1 for background.
    scale : float
        Metres per input unit.
    units : str
        ``"m"``, ``"cm"`` or ``"mm"`` (given or guessed).
    up_axis : str
        Input axis pointing up: ``"x"``, ``"y"``, ``"z"``, or with a ``"-"``
        prefix when the body stands along the negative axis.
    rotation : (3, 3) float
        Proper rotation from input axes to canonical axes.
    origin : (3,) float
        Input coordinates of the canonical origin (under the body centre, at
        the lowest body point). ``canonical = (points - origin) @ rotation.T * scale``.
    working_points : (w, 3) float
        Working points in the canonical frame (metres, +z up).
    working_faces : (m, 3) int or None
        Triangles over the working points (mesh input kept at full
        resolution only), else None.
    diagnostics : dict
        Counts and choices made (floor points, clusters dropped, voxel
        sizes, guesses), for logs and reports.
    """

    body_mask: np.ndarray
    working_index: np.ndarray
    input_to_working: np.ndarray
    scale: float
    units: str
    up_axis: str
    rotation: np.ndarray
    origin: np.ndarray
    working_points: np.ndarray
    working_faces: np.ndarray | None = None
    diagnostics: dict = field(default_factory=dict)

    @property
    def n_input(self) -> int:
        """Number of input points."""
        return int(len(self.body_mask))

    @property
    def n_working(self) -> int:
        """Number of working points."""
        return int(len(self.working_index))

    def to_canonical(self, points: np.ndarray) -> np.ndarray:
        """Input coordinates -> canonical metres (+z up).

        Parameters
        ----------
        points : (m, 3) float
            Input coordinates.

        Returns
        -------
        canonical : (m, 3) float
        """
        return (np.asarray(points, dtype=float) - self.origin) @ self.rotation.T * self.scale

    def to_input(self, canonical: np.ndarray) -> np.ndarray:
        """Canonical metres -> input coordinates (inverse of :meth:`to_canonical`).

        Parameters
        ----------
        canonical : (m, 3) float

        Returns
        -------
        points : (m, 3) float
        """
        return (np.asarray(canonical, dtype=float) / self.scale) @ self.rotation + self.origin

    def reoriented(self, up_axis: str, points: np.ndarray) -> "PreparedScan":
        """The same body and working points, with another input axis taken as up.

        Only the frame changes: the working points are the same input
        points, expressed in the new canonical frame (origin again under
        the body centre, at its lowest point), so anything intrinsic
        computed on them (a Laplacian, HKS) still holds.

        Parameters
        ----------
        up_axis : {"x", "y", "z", "-x", "-y", "-z"}
        points : (n, 3) float
            The input points this scan was prepared from.

        Returns
        -------
        PreparedScan
        """
        rotation = up_rotation(up_axis)
        # canonical offsets from the old origin, in the new axes
        moved = self.working_points @ self.rotation @ rotation.T
        body = np.asarray(points, dtype=float)[self.body_mask]
        low = float(np.min((body - self.origin) @ rotation[2])) * self.scale
        shift = np.array([np.median(moved[:, 0]), np.median(moved[:, 1]), low])
        working_points = moved - shift
        diagnostics = dict(self.diagnostics, up_axis=up_axis)
        diagnostics["height_m"] = float(
            np.max((body - self.origin) @ rotation[2]) * self.scale - low
        )
        return PreparedScan(
            body_mask=self.body_mask,
            working_index=self.working_index,
            input_to_working=self.input_to_working,
            scale=self.scale,
            units=self.units,
            up_axis=up_axis,
            rotation=rotation,
            origin=self.origin + (shift / self.scale) @ rotation,
            working_points=working_points,
            working_faces=self.working_faces,
            diagnostics=diagnostics,
        )


# --------------------------------------------------------------------------- voxels


def _voxel_keys(points: np.ndarray, size: float, lo: np.ndarray) -> np.ndarray:
    cells = np.floor((points - lo) / size).astype(np.int64)
    # cells are >= 0; pack three 21-bit coordinates into one int64 key.
    cells = np.minimum(cells, (1 << 21) - 1)
    return (cells[:, 0] << 42) | (cells[:, 1] << 21) | cells[:, 2]


def _count_voxels(points: np.ndarray, size: float, lo: np.ndarray) -> int:
    return int(len(np.unique(_voxel_keys(points, size, lo))))


def voxel_size_for_count(
    points: np.ndarray,
    target: int,
    lo: np.ndarray | None = None,
    tolerance: float = 0.05,
    max_steps: int = 6,
) -> float:
    """Voxel size whose grid has about ``target`` occupied voxels.

    On a surface the occupied count goes roughly as size**-2; the search
    steps by that law until the target is bracketed, then by secants in
    log-log. Sizes are rounded to 3 significant digits at every step.

    Parameters
    ----------
    points : (n, 3) float
    target : int
        Wanted number of occupied voxels.
    lo : (3,) float, optional
        Grid corner (default: the points' minimum).
    tolerance : float
        Accepted relative miss of the count.
    max_steps : int
        Most counts to try; the best one tried is returned.

    Returns
    -------
    size : float
        In the points' units.
    """
    lo = points.min(axis=0) if lo is None else lo
    q_lo, q_hi = np.quantile(points, [0.01, 0.99], axis=0)
    extent = float(np.max(q_hi - q_lo))  # of the bulk: stray points would inflate it
    if not extent > 0:
        extent = float(np.max(points.max(axis=0) - lo))
        if not extent > 0:
            return 1.0
    target = max(int(target), 1)
    size = _round3(extent / np.sqrt(target / 6.0))  # box surface ~ 6 extent^2
    small: tuple[float, int] | None = None  # (size, count) with count > target
    large: tuple[float, int] | None = None  # (size, count) with count < target
    tried: list[tuple[float, float]] = []
    for _ in range(max_steps):
        count = _count_voxels(points, size, lo)
        tried.append((abs(np.log(max(count, 1) / target)), size))
        if abs(count - target) <= tolerance * target or count == 0:
            break
        if count > target:
            small = (size, count)
        else:
            large = (size, count)
        if small is not None and large is not None:
            # secant in log-log between the bracketing sizes
            slope = np.log(small[1] / large[1]) / np.log(small[0] / large[0])
            guess = small[0] * (target / small[1]) ** (1.0 / slope) if slope < 0 else np.nan
            if not small[0] < guess < large[0]:
                guess = np.sqrt(small[0] * large[0])
        else:
            guess = size * float(np.clip(np.sqrt(max(count, 1) / target), 0.25, 4.0))
        new = _round3(guess)
        if new == size:
            break
        size = new
    # the count is not monotonic in the size (a flat floor may straddle one
    # layer of voxels or two): keep the best size tried
    return float(min(tried)[1])


def _round3(x: float) -> float:
    """Round to 3 significant digits.

    Sizes then agree exactly between metres, centimetres and millimetres (and
    between runs whose coordinates differ by round-off), so the grids do too.
    """
    return float(f"{x:.3g}")


def voxel_representatives(
    points: np.ndarray, size: float, lo: np.ndarray, valid: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """One representative point per occupied voxel.

    The representative is the point nearest the centre of its voxel, ties
    (duplicates) broken by coordinates, so the choice depends neither on the
    order of the points nor on their units. One stable sort of the voxel keys
    does all the work.

    Parameters
    ----------
    points : (n, 3) float
    size : float
        Voxel edge, in the points' units.
    lo : (3,) float
        Grid corner.
    valid : (n,) bool, optional
        Only these points may represent (and occupy) a voxel.

    Returns
    -------
    reps : (v,) int
        Index into ``points`` of each voxel's representative, voxels in key order.
    voxel_of : (n,) int
        Voxel (index into ``reps``) of every point; -1 for a point whose voxel
        holds no valid point.
    """
    n = len(points)
    rel = (points - lo) / size
    cells = np.floor(rel)
    keys = _voxel_keys(points, size, lo)
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    new_voxel = np.empty(n, dtype=bool)
    new_voxel[:1] = True
    new_voxel[1:] = sorted_keys[1:] != sorted_keys[:-1]
    vox_sorted = np.cumsum(new_voxel) - 1
    # distance to the cube's centre, in voxel units: scale-free, and without the
    # exact ties that the centroid of a two-point voxel would create
    d2 = np.sum((rel - cells - 0.5) ** 2, axis=1)
    if valid is not None:
        d2 = np.where(valid, d2, np.inf)
    d_sorted = d2[order]
    dmin = np.minimum.reduceat(d_sorted, np.flatnonzero(new_voxel))
    is_best = (d_sorted == dmin[vox_sorted]) & np.isfinite(d_sorted)
    best, bv = order[is_best], vox_sorted[is_best]  # several per voxel only on ties
    if len(best) and np.any(bv[1:] == bv[:-1]):  # ties: smallest coordinates win
        sub = np.lexsort((points[best, 2], points[best, 1], points[best, 0], bv))
        best, bv = best[sub], bv[sub]
    first = np.r_[True, bv[1:] != bv[:-1]] if len(bv) else np.zeros(0, dtype=bool)
    reps = best[first]
    rep_of_voxel = np.full(int(vox_sorted[-1]) + 1 if n else 0, -1, dtype=np.int64)
    rep_of_voxel[bv[first]] = np.arange(len(reps))
    voxel_of = np.empty(n, dtype=np.int64)
    voxel_of[order] = rep_of_voxel[vox_sorted]
    return reps, voxel_of


# --------------------------------------------------------------------------- floor


def _others(a: int) -> list[int]:
    """The two axes other than ``a``."""
    return [b for b in range(3) if b != a]


def _find_floor(
    reps: np.ndarray, voxel: float, min_fraction: float = 0.04
) -> tuple[str, np.ndarray, np.ndarray, float] | None:
    """Look for a floor slab at either end of each coordinate axis.

    A floor is a thin slab (a few voxels thick) at the extreme of an axis that
    holds at least ``min_fraction`` of the representatives, is wider, in both
    other directions, than half the scan's extent (5-95% quantiles) along them, and fills at
    least half of its bounding rectangle (a flat T-posed body seen edge-on
    does not). A plane is then fitted to it robustly (the scanner need not be
    level) and must be flat: residuals under one voxel.

    Parameters
    ----------
    reps : (v, 3) float
        Voxel representatives.
    voxel : float
        Cleaning voxel size.

    Returns
    -------
    floor : tuple or None
        ``(up, centre (3,), normal (3,), band)``: the up axis implied by the
        floor (``"z"``, ``"-y"``, ...), a point on the plane, its unit normal
        pointing up, and the thickness above the plane that counts as floor;
        None if there is no floor.
    """
    v = len(reps)
    best = (0.0, None, None)
    # extent of the scan, robust to stray points (they may be a few % of the voxels)
    lo_all = np.quantile(reps, 0.05, axis=0)
    hi_all = np.quantile(reps, 0.95, axis=0)
    for a in range(3):
        others = [b for b in range(3) if b != a]
        for sign in (1.0, -1.0):
            coord = sign * reps[:, a]
            # the densest thin layer near the low end of the bulk (5-95% quantiles:
            # stray points, a few % of the voxels, may lie below the floor)
            q05, q95 = np.quantile(coord, [0.05, 0.95])
            reach = 0.25 * (q95 - q05)
            start = q05 - reach
            height = coord - start
            near = (height >= 0) & (height < 2 * reach)
            if near.sum() < min_fraction * v:
                continue
            hist = np.bincount(np.floor(height[near] / voxel).astype(int))
            peak = int(np.argmax(hist))
            slab = near & (height >= (peak - 1.5) * voxel) & (height < (peak + 2.5) * voxel)
            frac = slab.sum() / v
            if np.mean(height < (peak - 1.5) * voxel) > 0.05:  # not at the end: no floor
                continue
            if frac < min_fraction:
                continue
            flat = reps[slab][:, others]
            q_lo, q_hi = np.quantile(
                flat, [0.01, 0.99], axis=0
            )  # stray points in the slab don't count
            span = q_hi - q_lo
            full = hi_all[others] - lo_all[others]
            # a floor is a filled area, not the silhouette of a flat body seen edge-on
            # (cells of 4 voxels: a floor far from the cameras is sparsely sampled)
            cell = 4.0 * voxel
            area = float(np.prod(np.maximum(span, cell)))
            inside = np.all((flat >= q_lo) & (flat <= q_hi), axis=1)
            cells = len(np.unique(np.floor(flat[inside] / cell).astype(np.int64), axis=0))
            fill = cells * cell * cell / area
            if np.all(span >= 0.5 * full) and fill >= 0.5 and frac > best[0]:
                best = (frac, ("" if sign > 0 else "-") + _AXES[a], slab)
    _, up, slab = best
    if up is None:
        return None
    a = _AXES.index(up[-1])
    want = np.zeros(3)
    want[a] = -1.0 if up.startswith("-") else 1.0
    inl = slab.copy()
    for _ in range(4):  # robust plane fit: refit on the points close to the last plane
        pts = reps[inl]
        centre = pts.mean(axis=0)
        normal = np.linalg.svd(pts - centre, full_matrices=False)[2][2]
        if normal @ want < 0:
            normal = -normal
        dist = (reps - centre) @ normal
        sigma = 1.4826 * float(np.median(np.abs(dist[inl]))) + 1e-12 * voxel
        new = slab & (np.abs(dist) < 3.0 * sigma + 0.25 * voxel)
        if new.sum() < 0.5 * slab.sum() or np.array_equal(new, inl):
            break
        inl = new
    if normal @ want < np.cos(np.radians(25)):  # a floor must face its axis
        return None
    flat_span = np.quantile(reps[inl] - centre, [0.05, 0.95], axis=0)
    extent_in_plane = float(np.min(np.abs(np.diff(flat_span, axis=0))[0][_others(a)]))
    log.debug(
        "floor candidate %s: sigma %.3g, voxel %.3g, span %.3g", up, sigma, voxel, extent_in_plane
    )
    # not flat: a floor is as thin as the scanner's noise, far thinner than it is wide
    if sigma > voxel or sigma > 0.01 * extent_in_plane:
        return None
    # 4 sigma: at 3 sigma a few floor points per 10,000 stay, and those next to a
    # foot join the body as one-point protrusions (measured on data_synth)
    band = 4.0 * sigma + 0.1 * voxel
    return up, centre, normal, float(band)


# --------------------------------------------------------------------------- components


def _components(reps: np.ndarray, radius: float) -> tuple[int, np.ndarray]:
    tree = cKDTree(reps)
    pairs = tree.query_pairs(radius, output_type="ndarray")
    n = len(reps)
    graph = sparse.coo_matrix(
        (np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n)
    )
    return connected_components(graph, directed=False)


# --------------------------------------------------------------------------- main


def _parse_up(up: str) -> str:
    text = str(up).strip().lower().lstrip("+")
    if text not in ("x", "y", "z", "-x", "-y", "-z"):
        raise InputError(f"up axis should be one of x, y, z, -x, -y, -z; got {up!r}")
    return text


def _parse_units(units: str | float) -> tuple[str, float]:
    if isinstance(units, (int, float)) and not isinstance(units, bool):
        if not np.isfinite(units) or units <= 0:
            raise InputError(f"units scale should be a positive number of metres, got {units!r}")
        return f"{float(units):g}m", float(units)
    text = str(units).strip().lower()
    if text not in UNIT_SCALES:
        raise InputError(f"units should be one of {', '.join(UNIT_SCALES)}; got {units!r}")
    return text, UNIT_SCALES[text]


def _clean_faces(faces: np.ndarray, n: int) -> np.ndarray:
    faces = np.asarray(faces)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise InputError(f"faces should have shape (m, 3), shape is {faces.shape}")
    if len(faces) and (faces.min() < 0 or faces.max() >= n):
        raise InputError(f"faces index vertices outside 0..{n - 1}")
    return faces.astype(np.int64)


def prepare_scan(
    points: np.ndarray,
    faces: np.ndarray | None = None,
    *,
    units: str | float | None = None,
    up: str | None = None,
    target_points: int = DEFAULT_TARGET_POINTS,
    clean_points: int = DEFAULT_CLEAN_POINTS,
    remove_floor: bool = True,
    min_cluster_fraction: float = 0.05,
    mesh_max_points: int | None = None,
) -> PreparedScan:
    """Find the body in a raw scan and choose its working subsample.

    Parameters
    ----------
    points : (n, 3) float
        Input coordinates (any units, any up axis).
    faces : (m, 3) int, optional
        Triangles of a mesh input.
    units : {"m", "cm", "mm"} or float, optional
        Input units (or metres per unit); guessed from the body height if None.
    up : {"x", "y", "z", "-x", "-y", "-z"}, optional
        Input axis pointing up; from the floor, else the body's longest axis, if None.
    target_points : int
        Approximate size of the working subsample.
    clean_points : int
        Approximate size of the grid on which floor and clusters are found.
    remove_floor : bool
        Look for and drop a floor.
    min_cluster_fraction : float
        Connected pieces smaller than this fraction of the largest are background.
    mesh_max_points : int, optional
        A mesh with at most this many body vertices keeps all of them, and
        its faces, as the working set (default: ``2 * target_points``);
        a larger mesh is subsampled as a point cloud.

    Returns
    -------
    PreparedScan

    Raises
    ------
    InputError
        Bad shapes, too many non-finite points, no plausible body size
        (when ``units`` is not given), or too little left after cleaning.
    """
    points = np.asarray(points, dtype=float)
    finite = finite_point_mask(points, min_points=MIN_WORKING_POINTS, what="points")
    n = len(points)
    if faces is not None:
        faces = _clean_faces(faces, n)
    if target_points < MIN_WORKING_POINTS:
        raise InputError(
            f"target_points should be at least {MIN_WORKING_POINTS}, got {target_points}"
        )
    diag: dict = {"n_input": n, "n_nonfinite": int(n - finite.sum())}

    fin_idx = np.flatnonzero(finite)
    fpts = points[fin_idx]
    lo = fpts.min(axis=0)

    _tick = time.perf_counter()
    timings: dict = {}
    # -- cleaning grid
    # a few points per voxel at least, so that neighbouring voxels touch
    clean_size = voxel_size_for_count(fpts, int(min(clean_points, max(len(fpts) // 3, 100))), lo)
    reps, voxel_of = voxel_representatives(fpts, clean_size, lo)
    rpts = fpts[reps]
    diag["clean_voxel"] = clean_size
    diag["n_clean_voxels"] = int(len(reps))

    timings["clean_grid_s"], _tick = time.perf_counter() - _tick, time.perf_counter()
    # -- floor: found on the representatives, removed point by point
    floor_up = None
    not_floor = np.ones(len(fpts), dtype=bool)
    if remove_floor:
        found = _find_floor(rpts, clean_size)
        if found is not None:
            floor_up, centre, normal, band = found
            not_floor = (fpts - centre) @ normal >= band
            log.info("floor found normal to %s: %d points", floor_up, int((~not_floor).sum()))
            if not_floor.sum() < MIN_WORKING_POINTS:
                raise InputError("nothing is left above the floor; no body found")
            diag["floor_band"] = band
            # re-bin what is above the floor for the cluster analysis
            reps, voxel_of = voxel_representatives(fpts, clean_size, lo, valid=not_floor)
            rpts = fpts[reps]
    diag["floor_up"] = floor_up
    diag["n_floor_points"] = int((~not_floor).sum())

    timings["floor_s"], _tick = time.perf_counter() - _tick, time.perf_counter()
    # -- components (stray outliers and small clusters)
    keep_rep = np.ones(len(reps), dtype=bool)
    # linking radius: a few voxels, or a few sampling spacings where the scan is sparser
    spacing = float(np.median(cKDTree(rpts).query(rpts, k=4, workers=-1)[0][:, 3]))
    link = 2.5 * max(clean_size, spacing)
    n_comp, comp = _components(rpts, link)
    diag["link_radius"] = link
    sizes = np.bincount(comp, minlength=n_comp)
    big = sizes >= min_cluster_fraction * sizes.max()
    keep_rep[~big[comp]] = False
    diag["n_components"] = int(n_comp)
    diag["n_components_kept"] = int(big.sum())
    diag["n_cluster_voxels_dropped"] = int(sizes[~big].sum())

    body_fin = not_floor & keep_rep[np.maximum(voxel_of, 0)]
    body_mask = np.zeros(n, dtype=bool)
    body_mask[fin_idx[body_fin]] = True
    body_pts = points[body_mask]
    if len(body_pts) < MIN_WORKING_POINTS:
        raise InputError(f"only {len(body_pts)} body points left after cleaning")

    timings["components_s"], _tick = time.perf_counter() - _tick, time.perf_counter()
    # -- units and up axis, guessed on the body's cleaning representatives
    # (an even sample of the surface, and 10-100x fewer than the points)
    body_rep_pts = rpts[keep_rep]
    if units is None:
        guessed = guess_units(body_rep_pts)
        if guessed is None:
            size = float(np.max(np.ptp(body_rep_pts, axis=0)))
            raise InputError(
                f"cannot guess the units: the body is {size:g} units long, not a person's size "
                "in m, cm or mm; pass units explicitly (--units)"
            )
        units_name, scale = guessed, UNIT_SCALES[guessed]
        diag["units_guessed"] = True
    else:
        units_name, scale = _parse_units(units)
        diag["units_guessed"] = False
    if up is None:
        up_axis = floor_up if floor_up is not None else guess_up_axis(body_rep_pts)
        diag["up_guessed"] = "floor" if floor_up is not None else "longest_axis"
    else:
        up_axis = _parse_up(up)
        diag["up_guessed"] = False
    rotation = up_rotation(up_axis)

    rotated = body_rep_pts @ rotation.T
    low = float(np.min(body_pts @ rotation[2]))
    origin_rot = np.array([np.median(rotated[:, 0]), np.median(rotated[:, 1]), low])
    origin = origin_rot @ rotation  # back to input axes
    canonical = (body_pts - origin) @ rotation.T * scale
    body_idx = np.flatnonzero(body_mask)

    timings["frame_s"], _tick = time.perf_counter() - _tick, time.perf_counter()
    # -- working set
    mesh_limit = 2 * target_points if mesh_max_points is None else mesh_max_points
    working_faces = None
    if faces is not None and len(faces) and body_mask.sum() <= mesh_limit:
        working_index, working_faces = _mesh_working_set(points, faces, body_mask)
        working_points = (points[working_index] - origin) @ rotation.T * scale
        diag["working"] = "mesh_vertices"
    else:
        if faces is not None:
            diag["working"] = "mesh_as_points"
            log.info("mesh with %d body vertices is subsampled as a point cloud", body_mask.sum())
        else:
            diag["working"] = "voxel"
        wlo = np.zeros(3)
        wlo[:2] = canonical[:, :2].min(axis=0)  # z already starts at 0
        # size search on the cleaning representatives (cheap), binning on all body points
        body_reps = canonical[np.searchsorted(body_idx, fin_idx[reps[keep_rep]])]
        wsize = voxel_size_for_count(body_reps, target_points, wlo)
        wreps, _ = voxel_representatives(canonical, wsize, wlo)
        if abs(len(wreps) - target_points) > 0.1 * target_points:  # the reps undercount
            wsize = _round3(wsize * np.sqrt(len(wreps) / target_points))
            wreps, _ = voxel_representatives(canonical, wsize, wlo)
        working_index = body_idx[wreps]
        working_points = canonical[wreps]
        diag["working_voxel_m"] = wsize
    w = len(working_index)
    if w < MIN_WORKING_POINTS:
        raise InputError(f"the working set has only {w} points; the scan is too small")

    timings["working_set_s"], _tick = time.perf_counter() - _tick, time.perf_counter()
    # -- map back
    tree = cKDTree(working_points)
    _, nearest = tree.query(canonical, k=1, workers=-1)
    input_to_working = np.full(n, -1, dtype=np.int64)
    input_to_working[body_idx] = nearest
    timings["map_back_s"] = time.perf_counter() - _tick
    diag["timings"] = timings
    diag.update(
        n_body=int(body_mask.sum()),
        n_background=int(n - body_mask.sum()),
        n_working=int(w),
        units=units_name,
        up_axis=up_axis,
        height_m=float(canonical[:, 2].max()),
    )
    log.info(
        "prepared scan: %d points, %d body, %d working; units %s, up %s, height %.2f m",
        n,
        diag["n_body"],
        w,
        units_name,
        up_axis,
        diag["height_m"],
    )
    return PreparedScan(
        body_mask=body_mask,
        working_index=working_index.astype(np.int64),
        input_to_working=input_to_working,
        scale=float(scale),
        units=units_name,
        up_axis=up_axis,
        rotation=rotation,
        origin=origin,
        working_points=working_points,
        working_faces=working_faces,
        diagnostics=diag,
    )


def _mesh_working_set(
    points: np.ndarray, faces: np.ndarray, body_mask: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Body vertices of a mesh used by a face (duplicates merged) and the faces over them.

    Returns
    -------
    keep : (w,) int
        Input indices of the working vertices, ascending.
    faces : (m, 3) int
        Triangles indexing ``keep``; faces touching background or collapsed
        by the merge are dropped.
    """
    body_idx = np.flatnonzero(body_mask)
    # merge exact duplicate vertices onto the lowest index of each position
    _, first, inverse = np.unique(points[body_idx], axis=0, return_index=True, return_inverse=True)
    canon = np.full(len(points), -1, dtype=np.int64)
    canon[body_idx] = body_idx[first][inverse.ravel()]
    f = canon[faces]
    f = f[np.all(f >= 0, axis=1)]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    keep = np.unique(f)
    remap = np.full(len(points), -1, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    return keep, remap[f]
