"""Discrete Laplace-Beltrami operator of a point cloud or a triangle mesh (paper eq. 6-8).

A thin, validating wrapper over robust-laplacian (Sharp & Crane 2020):
``point_cloud_laplacian`` for clouds, ``mesh_laplacian`` (intrinsic Delaunay,
cotangent weights, tolerant of non-manifold input) for meshes. Both return the
weak (stiffness) Laplacian ``L``, symmetric positive semi-definite with
non-positive off-diagonals, and the lumped (diagonal) mass matrix ``M``: the
paper's ``L`` and ``B`` of eq. 8-9.

Inputs are checked here because robust-laplacian does not: one NaN point
silently wrecks the spectrum, and duplicate points break the local
triangulations (measured; see STYLE.md). The points are also centred first:
robust-laplacian's result depends on where the cloud sits (far from the
origin its local triangulations degrade), the true operator does not.
"""

from __future__ import annotations

import logging

import numpy as np
import robust_laplacian
from scipy import sparse

from .errors import InputError

__all__ = ["laplacian", "DEFAULT_NEIGHBOURS", "MOLLIFY_FACTOR"]

log = logging.getLogger(__name__)

#: neighbours of robust-laplacian's local Delaunay triangulations.
DEFAULT_NEIGHBOURS = 30

#: robust-laplacian's intrinsic mollification, relative to the mean edge length.
MOLLIFY_FACTOR = 1e-5


def _check_points(points: np.ndarray, what: str) -> np.ndarray:
    points = np.ascontiguousarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InputError(f"`{what}` should have shape (n, 3), shape is {points.shape}")
    if len(points) < 4:
        raise InputError(f"`{what}` has {len(points)} points; a Laplacian needs at least 4")
    bad = ~np.all(np.isfinite(points), axis=1)
    if bad.any():
        raise InputError(
            f"`{what}` has {int(bad.sum())} non-finite points "
            f"(first at row {int(np.argmax(bad))}); "
            "drop them first (pcseg.prepare.prepare_scan does)"
        )
    return points


def laplacian(
    points: np.ndarray,
    faces: np.ndarray | None = None,
    *,
    n_neighbors: int = DEFAULT_NEIGHBOURS,
    mollify_factor: float = MOLLIFY_FACTOR,
) -> tuple[sparse.csr_matrix, sparse.csr_matrix]:
    """Weak Laplacian and lumped mass matrix.

    Parameters
    ----------
    points : (n, 3) float
        Finite, distinct points (metres, for eigenvalues in 1/m^2).
    faces : (m, 3) int, optional
        Triangles; when given the mesh Laplacian is used.
    n_neighbors : int
        Neighbours per point of the point-cloud Laplacian.
    mollify_factor : float
        Intrinsic mollification of degenerate triangles.

    Returns
    -------
    L : (n, n) sparse float
        Symmetric, positive semi-definite, rows summing to zero.
    M : (n, n) sparse float
        Diagonal, positive: the area (m^2) each point stands for.

    Raises
    ------
    InputError
        Wrong shapes, non-finite or duplicate points, bad face indices.
    """
    points = _check_points(points, "points")
    n = len(points)
    # robust-laplacian is not translation-invariant: shifting a unit-sized cloud
    # by 1 changed hundreds of entries of L and by 5 the masses by up to 79%
    # (measured); the operator of the centred cloud is the same operator.
    points = points - points.mean(axis=0)
    if faces is None:
        _, counts = np.unique(points, axis=0, return_counts=True)
        if np.any(counts > 1):
            raise InputError(
                f"`points` has {int(np.sum(counts - 1))} duplicate points; merge them first "
                "(pcseg.prepare.prepare_scan does)"
            )
        k = int(min(n_neighbors, n - 1))
        L, M = robust_laplacian.point_cloud_laplacian(
            points, mollify_factor=mollify_factor, n_neighbors=k
        )
    else:
        faces = np.ascontiguousarray(faces, dtype=np.int64)
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise InputError(f"`faces` should have shape (m, 3), shape is {faces.shape}")
        if len(faces) == 0:
            raise InputError("`faces` is empty")
        if faces.min() < 0 or faces.max() >= n:
            raise InputError(f"`faces` index vertices outside 0..{n - 1}")
        L, M = robust_laplacian.mesh_laplacian(points, faces, mollify_factor=mollify_factor)
    L = sparse.csr_matrix(L)
    M = sparse.csr_matrix(M)
    mass = M.diagonal()
    if not np.all(np.isfinite(mass)) or np.any(mass <= 0):
        bad = int(np.sum(~(mass > 0)))
        raise InputError(
            f"the Laplacian has {bad} points with zero or invalid area "
            "(unreferenced mesh vertices or degenerate geometry)"
        )
    return L, M
