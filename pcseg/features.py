"""HKS feature points (paper Section 5.1, eq. 12-13, Steps 1-6).

Steps, as the paper gives them:

1. HKS at several diffusion times t (:mod:`pcseg.hks`);
2. ``DHKS_t^i(x) = HKS_t(x) - HKS_t(x_i)`` over the k nearest neighbours
   (eq. 12) and ``p_t(x) = sum_i DHKS_t^i(x) / HKS_t(x)`` (eq. 13);
3. sort p_t descending;
4. keep the first l points at each t;
5. the union over all t;
6. remove the redundant points: the candidates of one protrusion merge into
   one, the strongest (greedy suppression within a geodesic radius on the
   surface graph). Picking the 13 semantic points from the candidates is the
   segmentation's job (issue 6), not this module's.

:func:`detect_features` runs everything from raw points; the pieces are pure
functions on arrays.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from .errors import InputError
from .hks import diffusion_times, heat_kernel_signature, normalize_hks
from .prepare import DEFAULT_TARGET_POINTS, PreparedScan, prepare_scan
from .spectral import DEFAULT_N_EIGS, SpectralBasis

__all__ = [
    "FeatureResult",
    "knn_neighbours",
    "dhks",
    "dhks_score",
    "top_points",
    "local_maxima",
    "surface_graph",
    "merge_redundant",
    "feature_points",
    "detect_features",
    "input_point_hks",
    "carry_to_input",
    "DEFAULT_MERGE_RADIUS",
]

log = logging.getLogger(__name__)

#: candidates closer than this many sqrt(surface area) along the surface merge.
DEFAULT_MERGE_RADIUS = 0.1


def knn_neighbours(points: np.ndarray, k: int = 5) -> np.ndarray:
    """The k nearest neighbours of every point, itself excluded.

    Parameters
    ----------
    points : (w, 3) float
    k : int

    Returns
    -------
    neighbours : (w, k) int
        Indices into ``points``, nearest first.
    """
    points = np.asarray(points, dtype=float)
    if not 1 <= k < len(points):
        raise InputError(f"k should be between 1 and {len(points) - 1}, got {k}")
    _, idx = cKDTree(points).query(points, k=k + 1, workers=-1)
    # the point itself is normally first; drop it wherever it appears
    self_col = idx == np.arange(len(points))[:, None]
    has_self = self_col.any(axis=1)
    out = np.where(has_self[:, None], 0, idx[:, :k])
    rows = np.flatnonzero(has_self)
    out[rows] = idx[rows][~self_col[rows]].reshape(len(rows), k)
    return out.astype(np.int64)


def dhks(hks: np.ndarray, neighbours: np.ndarray) -> np.ndarray:
    """``DHKS_t^i(x) = HKS_t(x) - HKS_t(x_i)`` (eq. 12).

    Parameters
    ----------
    hks : (w, T) float
    neighbours : (w, k) int

    Returns
    -------
    dhks : (w, k, T) float
    """
    hks = np.asarray(hks, dtype=float)
    return hks[:, None, :] - hks[neighbours]


def dhks_score(hks: np.ndarray, neighbours: np.ndarray) -> np.ndarray:
    """``p_t(x) = sum_i DHKS_t^i(x) / HKS_t(x)`` (eq. 13).

    Large where x stands above its neighbours: a local maximum of the heat
    left behind, the tip of a protrusion. Unchanged by any per-t scaling of
    the HKS (units, normalisation).

    Parameters
    ----------
    hks : (w, T) float
        Positive HKS.
    neighbours : (w, k) int
        From :func:`knn_neighbours`.

    Returns
    -------
    p : (w, T) float
    """
    hks = np.asarray(hks, dtype=float)
    neighbours = np.asarray(neighbours)
    if hks.ndim != 2 or neighbours.ndim != 2 or len(neighbours) != len(hks):
        raise InputError(
            "hks (w, T) and neighbours (w, k) should agree, "
            f"shapes are {hks.shape}, {neighbours.shape}"
        )
    k = neighbours.shape[1]
    return k - hks[neighbours].sum(axis=1) / hks


def local_maxima(hks: np.ndarray, graph: sparse.spmatrix) -> np.ndarray:
    """Points whose HKS is at least that of every graph neighbour, per time.

    Parameters
    ----------
    hks : (w, T) float
    graph : (w, w) sparse
        Surface graph (:func:`surface_graph`); only its pattern is used.

    Returns
    -------
    is_max : (w, T) bool
        Isolated points (no neighbours) are not maxima.
    """
    hks = np.asarray(hks, dtype=float)
    g = sparse.csr_matrix(graph)
    if g.shape != (len(hks), len(hks)):
        raise InputError(f"graph should be ({len(hks)}, {len(hks)}), shape is {g.shape}")
    deg = np.diff(g.indptr)
    has = deg > 0
    starts = g.indptr[:-1][has]
    out = np.zeros(hks.shape, dtype=bool)
    for t in range(hks.shape[1]):
        nb_max = np.maximum.reduceat(hks[g.indices, t], starts)
        out[has, t] = hks[has, t] >= nb_max
    return out


def top_points(
    p: np.ndarray,
    l: int = 50,  # noqa: E741 - the paper's name
    eligible: np.ndarray | None = None,
) -> list[np.ndarray]:
    """The l points of largest p_t at each t (Steps 3-4).

    Parameters
    ----------
    p : (w, T) float
    l : int
    eligible : (w, T) bool, optional
        Only these points compete (e.g. :func:`local_maxima`).

    Returns
    -------
    top : list of T (j,) int
        Point indices per time, best first, j <= l; ties go to the lower index.
    """
    p = np.asarray(p, dtype=float)
    if l < 1:
        raise InputError(f"l should be at least 1, got {l}")
    out = []
    for t in range(p.shape[1]):
        idx = np.arange(len(p)) if eligible is None else np.flatnonzero(eligible[:, t])
        order = idx[np.argsort(-p[idx, t], kind="stable")]
        out.append(order[:l])
    return out


def surface_graph(
    points: np.ndarray, L: sparse.spmatrix | None = None, k: int = 8
) -> sparse.csr_matrix:
    """A graph along the surface, edges weighted by length.

    Parameters
    ----------
    points : (w, 3) float
    L : (w, w) sparse, optional
        A Laplacian whose off-diagonal pattern gives the edges (its local
        triangulations follow the surface); else a symmetric kNN graph.
    k : int
        Neighbours of the kNN graph when ``L`` is not given.

    Returns
    -------
    graph : (w, w) sparse float
        Symmetric; entries are Euclidean edge lengths.
    """
    points = np.asarray(points, dtype=float)
    w = len(points)
    if L is not None:
        coo = sparse.triu(sparse.coo_matrix(L), k=1)
        i, j = coo.row, coo.col
        keep = coo.data != 0
        i, j = i[keep], j[keep]
    else:
        idx = knn_neighbours(points, min(k, w - 1))
        i = np.repeat(np.arange(w), idx.shape[1])
        j = idx.ravel()
    length = np.linalg.norm(points[i] - points[j], axis=1)
    length = np.maximum(length, 1e-12)
    g = sparse.coo_matrix((length, (i, j)), shape=(w, w)).tocsr()
    return g.maximum(g.T).tocsr()


def merge_redundant(
    candidates: np.ndarray, strength: np.ndarray, graph: sparse.spmatrix, radius: float
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Greedy suppression: the strongest candidate absorbs all within ``radius`` along the graph.

    Parameters
    ----------
    candidates : (c,) int
        Point indices.
    strength : (c,) float
        Larger is stronger; ties go to the lower point index.
    graph : (w, w) sparse float
        Surface graph with edge lengths.
    radius : float
        Geodesic merge radius (same units as the graph).

    Returns
    -------
    kept : (m,) int
        Positions into ``candidates`` of the survivors, strongest first.
    members : list of (j,) int
        For each survivor, the positions into ``candidates`` it absorbed (itself included).
    """
    candidates = np.asarray(candidates)
    order = np.lexsort((candidates, -np.asarray(strength, float)))
    alive = np.ones(len(candidates), dtype=bool)
    kept: list[int] = []
    members: list[np.ndarray] = []
    for pos in order:
        if not alive[pos]:
            continue
        dist = dijkstra(graph, directed=False, indices=int(candidates[pos]), limit=radius)
        near = alive & (dist[candidates] <= radius)
        near[pos] = True
        kept.append(int(pos))
        members.append(np.flatnonzero(near))
        alive &= ~near
    return np.array(kept, dtype=np.int64), members


def feature_points(
    points: np.ndarray,
    hks: np.ndarray,
    *,
    k: int = 5,
    l: int = 50,  # noqa: E741 - the paper's name
    graph: sparse.spmatrix | None = None,
    merge_radius: float | None = None,
    neighbours: np.ndarray | None = None,
    local_max: bool = True,
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Feature points from the HKS at several times (Steps 2-6 without the semantic choice).

    Parameters
    ----------
    points : (w, 3) float
        Working points (any units; the merge radius is relative to the surface size).
    hks : (w, T) float
        HKS at T diffusion times.
    k : int
        Neighbours of eq. 12 (the paper's k = 5).
    l : int
        Points kept per time (the paper's l = 50).
    graph : (w, w) sparse, optional
        Surface graph for merging (:func:`surface_graph`); a kNN graph if None.
    merge_radius : float, optional
        Geodesic merge radius in the points' units; default
        ``DEFAULT_MERGE_RADIUS * sqrt(area)``, the area estimated from the
        graph's edge lengths. 0 keeps every point of the union.
    neighbours : (w, k) int, optional
        Precomputed neighbours for eq. 12.
    local_max : bool
        Rank only the local maxima of HKS_t on the surface graph (eq. 15 of
        the paper's reference [20]). On a raw, irregularly sampled cloud the
        k-neighbour sum of eq. 13 is dominated by first-order terms on slopes
        (the neighbours are never symmetric), so without this the top l sit
        on steep flanks, not on the tips (measured: notes/features.md).

    Returns
    -------
    candidates : (c,) int
        Point indices, strongest first; each protrusion is represented by its
        member of largest HKS (the tip).
    scores : (c,) float
        Strength: the sum over the times where the candidate (or a point it
        absorbed) was in the top l of ``p_t / max p_t``; between 0 and T.
    times_found : list of (j,) int
        For each candidate, the indices of the times where its protrusion
        was in the top l.
    """
    points = np.asarray(points, dtype=float)
    hks = np.asarray(hks, dtype=float)
    if hks.ndim != 2 or len(hks) != len(points):
        raise InputError(f"hks should have shape ({len(points)}, T), shape is {hks.shape}")
    if neighbours is None:
        neighbours = knn_neighbours(points, k)
    p = dhks_score(hks, neighbours)
    if graph is None:
        graph = surface_graph(points)
    eligible = local_maxima(hks, graph) if local_max else None
    top = top_points(p, l, eligible)
    T = hks.shape[1]
    w = len(points)
    # per point: relative strength summed over the times where it is in the top l
    strength = np.zeros(w)
    found = np.zeros((w, T), dtype=bool)
    peaks = np.zeros(T)
    for t in range(T):
        sel = top[t]
        if len(sel) == 0:
            continue
        peaks[t] = p[sel[0], t]
        rel = p[sel, t] / peaks[t] if peaks[t] > 0 else np.ones(len(sel))
        strength[sel] += rel
        found[sel, t] = True
    union = np.flatnonzero(found.any(axis=1))  # Step 5
    if merge_radius is None:
        merge_radius = DEFAULT_MERGE_RADIUS * np.sqrt(_graph_area(points, graph))
    if merge_radius <= 0:
        kept = np.lexsort((union, -strength[union]))
        members = [np.array([i]) for i in kept]
    else:
        kept, members = merge_redundant(union, strength[union], graph, merge_radius)
    # each protrusion is represented by its member of largest HKS (summed over
    # the times, each time relative to its mean): the tip, where the most heat
    # stays. The member with the sharpest p_t can be a knuckle or the thumb
    # (measured on data_synth hands: 11 cm from the fingertip).
    relative_hks = hks / np.mean(hks, axis=0)
    candidates = np.empty(len(kept), dtype=np.int64)
    scores = np.empty(len(kept))
    times_found = []
    for c, mem in enumerate(members):
        pts = union[mem]
        candidates[c] = pts[int(np.argmax(relative_hks[pts].sum(axis=1)))]
        hit = found[pts].any(axis=0)
        times_found.append(np.flatnonzero(hit))
        # strength of the protrusion: best relative p_t at each time it was found
        rel = np.zeros(T)
        for t in np.flatnonzero(hit):
            vals = p[pts[found[pts, t]], t]
            rel[t] = vals.max() / peaks[t] if peaks[t] > 0 else 1.0
        scores[c] = rel.sum()
    order = np.lexsort((candidates, -scores))
    return candidates[order], scores[order], [times_found[i] for i in order]


def _graph_area(points: np.ndarray, graph: sparse.spmatrix) -> float:
    """Surface area estimate: each point stands for a disc of its mean edge length."""
    g = sparse.csr_matrix(graph)
    deg = np.diff(g.indptr)
    mean_len = np.asarray(g.sum(axis=1)).ravel() / np.maximum(deg, 1)
    return float(np.sum(mean_len**2) * np.sqrt(3) / 2)


@dataclass
class FeatureResult:
    """Everything :func:`detect_features` computed.

    Attributes
    ----------
    prepared : PreparedScan
        Body mask, working subsample, canonical frame.
    basis : SpectralBasis
        Laplacian and eigenpairs of the working points.
    times : (T,) float
        Diffusion times (m^2, canonical frame).
    hks : (w, T) float
        Normalised HKS (mean 1 over the surface) at the working points.
    candidates : (c,) int
        Indices into the working points, strongest first.
    candidate_scores : (c,) float
        See :func:`feature_points`.
    candidate_times : list of (j,) float
        The diffusion times at which each candidate was found.
    diagnostics : dict
        Timings per stage and the choices made.
    """

    prepared: PreparedScan
    basis: SpectralBasis
    times: np.ndarray
    hks: np.ndarray
    candidates: np.ndarray
    candidate_scores: np.ndarray
    candidate_times: list
    diagnostics: dict = field(default_factory=dict)

    @property
    def candidate_input_index(self) -> np.ndarray:
        """(c,) int: the input point of each candidate."""
        return self.prepared.working_index[self.candidates]

    @property
    def candidate_points(self) -> np.ndarray:
        """(c, 3) float: candidates in canonical metres."""
        return self.prepared.working_points[self.candidates]


def detect_features(
    points: np.ndarray,
    faces: np.ndarray | None = None,
    *,
    units: str | float | None = None,
    up: str | None = None,
    k: int = 5,
    l: int = 50,  # noqa: E741 - the paper's name
    times: np.ndarray | None = None,
    n_times: int = 8,
    n_eigs: int = DEFAULT_N_EIGS,
    target_points: int = DEFAULT_TARGET_POINTS,
    merge_radius: float = DEFAULT_MERGE_RADIUS,
    prepared: PreparedScan | None = None,
    basis: SpectralBasis | None = None,
) -> FeatureResult:
    """HKS feature points of a raw scan, in one call.

    Parameters
    ----------
    points : (n, 3) float
        Input coordinates.
    faces : (m, 3) int, optional
        Mesh triangles.
    units, up
        See :func:`pcseg.prepare.prepare_scan` (guessed when None).
    k : int
        Neighbours of eq. 12.
    l : int
        Points kept per diffusion time.
    times : (T,) float, optional
        Diffusion times in m^2 (canonical frame); default
        :func:`pcseg.hks.diffusion_times` with ``n_times``.
    n_times : int
        Number of times when ``times`` is None.
    n_eigs : int
        Eigenpairs of the basis.
    target_points : int
        Working subsample size.
    merge_radius : float
        Redundancy merge radius, in units of sqrt(surface area).
    prepared, basis : optional
        Reuse earlier results (``basis`` must belong to ``prepared``).

    Returns
    -------
    FeatureResult
    """
    timings: dict = {}
    t0 = time.perf_counter()
    if prepared is None:
        prepared = prepare_scan(points, faces, units=units, up=up, target_points=target_points)
    t1 = time.perf_counter()
    timings["prepare_s"] = t1 - t0
    if basis is None:
        basis = SpectralBasis.from_points(
            prepared.working_points, prepared.working_faces, n_eigs=n_eigs
        )
    t2 = time.perf_counter()
    timings["laplacian_s"] = basis.diagnostics.get("laplacian_s", np.nan)
    timings["eigs_s"] = basis.diagnostics.get("eigs_s", np.nan)
    if times is None:
        times = diffusion_times(basis.evals, n_times)
    times = np.asarray(times, dtype=float)
    raw = heat_kernel_signature(basis.evals, basis.evecs, times)
    hks = normalize_hks(raw, basis.evals, times, basis.area)
    t3 = time.perf_counter()
    timings["hks_s"] = t3 - t2
    graph = surface_graph(prepared.working_points, basis.L)
    radius = merge_radius * np.sqrt(basis.area)
    cand, scores, tfound = feature_points(
        prepared.working_points, hks, k=k, l=l, graph=graph, merge_radius=radius
    )
    t4 = time.perf_counter()
    timings["features_s"] = t4 - t3
    timings["total_s"] = t4 - t0
    diag = {
        "timings": timings,
        "k": k,
        "l": l,
        "n_times": len(times),
        "merge_radius_m": float(radius),
        "area_m2": basis.area,
        "n_candidates": int(len(cand)),
    }
    log.info(
        "%d feature candidates from %d times (%.2f s)", len(cand), len(times), timings["total_s"]
    )
    return FeatureResult(
        prepared=prepared,
        basis=basis,
        times=times,
        hks=hks,
        candidates=cand,
        candidate_scores=scores,
        candidate_times=[times[t] for t in tfound],
        diagnostics=diag,
    )


def input_point_hks(
    points: np.ndarray,
    faces: np.ndarray | None = None,
    n_times: int = 8,
    *,
    units: str | float | None = None,
    up: str | None = None,
    target_points: int = DEFAULT_TARGET_POINTS,
    n_eigs: int = DEFAULT_N_EIGS,
    prepared: PreparedScan | None = None,
    basis: SpectralBasis | None = None,
) -> np.ndarray:
    """Normalised HKS carried to every input point (for colouring).

    Parameters
    ----------
    points : (n, 3) float
    faces : (m, 3) int, optional
    n_times : int
        Number of diffusion times (log-spaced, :func:`pcseg.hks.diffusion_times`).
    units, up : optional
        See :func:`pcseg.prepare.prepare_scan`.
    target_points, n_eigs : int
        Working subsample size and number of eigenpairs.
    prepared, basis : optional
        Reuse earlier results.

    Returns
    -------
    hks : (n, n_times) float
        Normalised HKS (mean 1 over the body surface) of each body point,
        interpolated from its nearest working points; NaN for background.
    """
    if prepared is None:
        prepared = prepare_scan(points, faces, units=units, up=up, target_points=target_points)
    if basis is None:
        basis = SpectralBasis.from_points(
            prepared.working_points, prepared.working_faces, n_eigs=n_eigs
        )
    times = diffusion_times(basis.evals, n_times)
    hks = normalize_hks(
        heat_kernel_signature(basis.evals, basis.evecs, times), basis.evals, times, basis.area
    )
    return carry_to_input(prepared, hks, np.asarray(points, dtype=float))


def carry_to_input(prepared: PreparedScan, values: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Interpolate per-working-point values to every input point.

    Inverse-distance weights over the 4 nearest working points (the nearest
    alone leaves visible steps); background points get NaN.

    Parameters
    ----------
    prepared : PreparedScan
    values : (w, T) float
    points : (n, 3) float
        The input points ``prepared`` was made from.

    Returns
    -------
    out : (n, T) float
    """
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    n = prepared.n_input
    out = np.full((n, values.shape[1]), np.nan)
    body = np.flatnonzero(prepared.body_mask)
    canon = prepared.to_canonical(points[body])
    kk = int(min(4, prepared.n_working))
    dist, idx = cKDTree(prepared.working_points).query(canon, k=kk, workers=-1)
    if kk == 1:
        dist, idx = dist[:, None], idx[:, None]
    wgt = 1.0 / np.maximum(dist, 1e-9 * max(float(dist.max()), 1e-300))
    exact = dist[:, 0] == 0
    wgt[exact] = 0.0
    wgt[exact, 0] = 1.0
    wgt /= wgt.sum(axis=1, keepdims=True)
    out[body] = np.einsum("nk,nkt->nt", wgt, values[idx])
    return out
