"""Geodesic distances on a kNN graph of a cloud that does not leak across contacts.

A plain kNN graph joins every pair of surfaces that touch (hands held
together, arms resting on the sides, thighs pressed together), so geodesics
jump across the contact. Along one smooth surface, graph edges lie in the
tangent plane; across a contact between two sheets they run along the normal.
The graph therefore keeps an edge only when it is nearly tangent to the
surface at both ends (and not much longer than the local spacing). Right at
the contact line the two sheets meet in a sharp crease whose neighbourhoods
are no sheet at all; points there keep no edges. Real concave blends (armpit,
crotch, neck) are smooth and stay connected.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

__all__ = [
    "estimate_normals",
    "pca_normals",
    "geodesic_graph",
    "geodesic_distances",
    "DistanceMemo",
    "largest_components",
    "shortest_path_tree",
    "path_to",
]

log = logging.getLogger(__name__)


def estimate_normals(points: np.ndarray, k: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Unoriented unit normals and surface variation by PCA of k nearest neighbours.

    The plane is fitted twice: the second time to the 60% of the neighbours
    nearest the first plane, so that a second surface close by does not tilt it.

    Parameters
    ----------
    points : (n, 3) float
    k : int
        Neighbourhood size.

    Returns
    -------
    normals : (n, 3) float
        Unit vectors along the smallest principal direction (sign arbitrary).
    variation : (n,) float
        Smallest eigenvalue over the sum of the three: about 0 on a smooth
        sheet, up to 1/3 where the neighbourhood is no surface at all (a sharp
        crease where two surfaces meet).
    """
    k = min(k, len(points))
    _, idx = cKDTree(points).query(points, k=k)
    nbrs = points[idx]
    normals, variation = pca_normals(nbrs)  # variation of the whole neighbourhood
    # a neighbourhood that reaches a second surface nearby (a hand over the
    # thigh) tilts the plane: fit again to the points nearest the first plane
    offset = np.abs(np.einsum("nkj,nj->nk", nbrs - points[:, None, :], normals))
    keep = np.argsort(offset, axis=1)[:, : max(3, int(0.6 * k))]
    normals, _ = pca_normals(np.take_along_axis(nbrs, keep[:, :, None], axis=1))
    return normals, variation


def pca_normals(nbrs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Normals and surface variation of neighbourhoods (n, k, 3); returns (n, 3), (n,).

    The normal is the smallest principal direction (sign arbitrary); the
    variation is the smallest eigenvalue over the sum of the three.
    """
    centred = nbrs - nbrs.mean(axis=1, keepdims=True)
    vals, vecs = np.linalg.eigh(np.einsum("nki,nkj->nij", centred, centred))
    return vecs[:, :, 0], vals[:, 0] / np.maximum(vals.sum(axis=1), 1e-300)


def geodesic_graph(
    points: np.ndarray,
    k: int = 10,
    max_normal_cosine: float = 0.5,
    max_length_ratio: float = 2.0,
    max_variation: float = np.inf,
) -> sparse.csr_matrix:
    """Symmetric kNN graph with Euclidean edge lengths, contact edges removed.

    Parameters
    ----------
    points : (n, 3) float
        Working points.
    k : int
        Neighbours per point.
    max_normal_cosine : float
        An edge is dropped when ``|cos|`` of its angle to the normal at either
        end exceeds this (0.5: the edge leaves the tangent plane by > 30°).
    max_length_ratio : float
        Edges longer than this times the nearest-neighbour spacing of the
        sparser end are dropped (a local spacing: random samples, unlike a
        voxel grid, vary too much for one global one).
    max_variation : float
        Points whose neighbourhood is this far from a sheet (see
        :func:`estimate_normals`) sit on the sharp crease where two surfaces
        touch; they keep no edges (a smooth sheet measures about 0.005). Off by
        default: on body scans at the working resolution, fingers, wrists and
        noise measure 0.02-0.05 as well, and cutting them (10-30% of the points,
        measured) breaks the body apart.

    Returns
    -------
    graph : (n, n) scipy.sparse.csr_matrix
        Edge weights are lengths, in the points' units.
    """
    n = len(points)
    normals, variation = estimate_normals(points)
    dist, idx = cKDTree(points).query(points, k=min(k + 1, n))
    dist, idx = dist[:, 1:], idx[:, 1:]
    rows = np.repeat(np.arange(n), idx.shape[1])
    cols = idx.ravel()
    lengths = dist.ravel()
    nearest = dist[:, 0]  # each point's own spacing (random samples vary a lot)
    edge = points[cols] - points[rows]
    unit = edge / np.maximum(lengths, 1e-12)[:, None]
    cos_a = np.abs(np.einsum("ij,ij->i", unit, normals[rows]))
    cos_b = np.abs(np.einsum("ij,ij->i", unit, normals[cols]))
    keep = (cos_a <= max_normal_cosine) & (cos_b <= max_normal_cosine)
    keep &= lengths <= max_length_ratio * np.maximum(nearest[rows], nearest[cols])
    keep &= lengths > 0
    smooth = variation <= max_variation
    keep &= smooth[rows] & smooth[cols]
    graph = sparse.coo_matrix((lengths[keep], (rows[keep], cols[keep])), shape=(n, n)).tocsr()
    graph = graph.maximum(graph.T).tocsr()
    log.debug(
        "geodesic graph: %d points (%d on creases), %d of %d edges kept",
        n,
        int((~smooth).sum()),
        int(keep.sum()),
        len(keep),
    )
    return graph


def largest_components(graph: sparse.csr_matrix, min_share: float = 0.02) -> np.ndarray:
    """Component id per node, with components smaller than ``min_share`` of nodes as -1.

    Returns
    -------
    component : (n,) int
        Component ids of the large components (0 the largest), -1 elsewhere.
    """
    n_comp, comp = csgraph.connected_components(graph, directed=False)
    sizes = np.bincount(comp, minlength=n_comp)
    order = np.argsort(-sizes, kind="stable")
    rank = np.empty(n_comp, dtype=np.int64)
    rank[order] = np.arange(n_comp)
    out = rank[comp]
    out[sizes[comp] < min_share * len(comp)] = -1
    return out


def geodesic_distances(graph: sparse.csr_matrix, sources) -> np.ndarray:
    """Shortest-path distances from each source to every node.

    Parameters
    ----------
    graph : (n, n) sparse matrix
        From :func:`geodesic_graph`.
    sources : int or sequence of int
        Node indices.

    Returns
    -------
    distances : (n,) float or (s, n) float
        ``inf`` where a node is unreachable; one row per source (1-D for an int).
    """
    single = np.ndim(sources) == 0
    d = csgraph.dijkstra(graph, directed=False, indices=np.atleast_1d(sources))
    return d[0] if single else d


class DistanceMemo:
    """Geodesic distances from nodes of one graph, each source's computed once.

    The extremities are chosen once per up axis tried, and the geodesic
    far points sampled when HKS misses one; the distances are the same
    every time (they do not depend on the frame).

    Parameters
    ----------
    graph : (n, n) sparse matrix
        From :func:`geodesic_graph`.
    """

    def __init__(self, graph: sparse.csr_matrix):
        self.graph = graph
        self._rows: dict[int, np.ndarray] = {}

    def __call__(self, sources) -> np.ndarray:
        """Distances from each source, as :func:`geodesic_distances`: (n,) or (s, n) float."""
        nodes = np.atleast_1d(np.asarray(sources, dtype=np.int64))
        missing = [node for node in dict.fromkeys(nodes.tolist()) if node not in self._rows]
        if missing:
            self._rows.update(zip(missing, geodesic_distances(self.graph, missing), strict=True))
        rows = np.array([self._rows[node] for node in nodes.tolist()])
        rows = rows.reshape(len(nodes), self.graph.shape[0])
        return rows[0] if np.ndim(sources) == 0 else rows


def shortest_path_tree(graph: sparse.csr_matrix, source: int) -> tuple[np.ndarray, np.ndarray]:
    """Distances and predecessors from ``source``; returns ((n,) float, (n,) int)."""
    d, pred = csgraph.dijkstra(graph, directed=False, indices=source, return_predecessors=True)
    return d, pred


def path_to(predecessors: np.ndarray, target: int) -> np.ndarray:
    """Node indices of the shortest path from the tree's source to ``target`` (source first)."""
    path = [target]
    while predecessors[path[-1]] >= 0:
        path.append(predecessors[path[-1]])
    return np.asarray(path[::-1], dtype=np.int64)
