"""Extract the body's surface as a triangle mesh (coarse-to-fine marching cubes).

The body's field is evaluated on a coarse grid first; only fine-grid nodes
near the coarse surface (a narrow band) are evaluated exactly, the rest take
the coarse sign. scikit-image's marching cubes then runs inside that band.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy import ndimage

from .body import Body

__all__ = ["extract_mesh"]

log = logging.getLogger(__name__)

#: fine grid step as a fraction of stature (7 mm for a 1.75 m person).
DEFAULT_STEP = 0.004
_REFINE = 4  # coarse step / fine step, a power of two


def _near_surface(values: np.ndarray, spacing: float, reach: float) -> np.ndarray:
    """Grid nodes within ``reach * spacing`` of the surface, or at a sign change; (shape) bool."""
    near = np.abs(values) < reach * spacing
    # every cell whose corners change sign holds surface, whatever the field's accuracy
    for axis in range(3):
        change = np.diff(np.signbit(values), axis=axis)
        lo_side = [slice(None)] * 3
        hi_side = [slice(None)] * 3
        lo_side[axis] = slice(0, -1)
        hi_side[axis] = slice(1, None)
        near[tuple(lo_side)] |= change
        near[tuple(hi_side)] |= change
    return near


def extract_mesh(body: Body, step: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate the zero level set of the body's signed distance.

    Parameters
    ----------
    body : Body
    step : float, optional
        Fine grid step, metres (default ``DEFAULT_STEP * stature``).

    Returns
    -------
    vertices : (v, 3) float64
        Metres, canonical body frame.
    faces : (f, 3) int64
        Triangles, counter-clockwise seen from outside (normals point out).
    """
    from skimage.measure import marching_cubes

    h = body.shape.stature_m
    fine = float(step) if step else DEFAULT_STEP * h
    coarse = fine * _REFINE
    lo, hi = body.bounds()
    lo = lo - 2 * coarse
    hi = hi + 2 * coarse
    shape = np.ceil((hi - lo) / coarse).astype(int) + 1
    axes = [lo[i] + coarse * np.arange(shape[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    values = body.sdf(grid).reshape(shape)
    spacing = coarse
    evaluated = int(values.size)
    while spacing > fine * 1.0001:  # halve the step, evaluating only near the surface
        # the corners of a cube the surface crosses lie within sqrt(3) finer steps of
        # it, and their nearest node of this level within sqrt(3) finer steps of them:
        # reach 2 * sqrt(3) / 2 = 1.73 of this level's steps (1.8 with a margin)
        near = _near_surface(values, spacing, 1.8)
        shape = (shape - 1) * 2 + 1
        spacing = spacing / 2.0
        nearest = [
            np.minimum((np.arange(shape[i]) + 1) // 2, values.shape[i] - 1) for i in range(3)
        ]
        band = near[np.ix_(*nearest)]
        values = np.where(values[np.ix_(*nearest)] < 0, -spacing * 2, spacing * 2).astype(
            np.float32
        )
        idx = np.nonzero(band)
        pts = lo + spacing * np.column_stack(idx).astype(np.float64)
        values[idx] = body.sdf(pts).astype(np.float32)
        evaluated += len(pts)
    evaluated += _repair(body, values, band, lo, spacing)
    log.debug("surface grid %s, %d field evaluations", tuple(shape), evaluated)
    verts, faces, _normals, _values = marching_cubes(
        values,
        level=0.0,
        spacing=(fine, fine, fine),
        mask=ndimage.binary_dilation(band),
        allow_degenerate=False,
    )
    verts = verts.astype(np.float64) + lo
    faces = faces.astype(np.int64)
    verts, faces = _largest_component(verts, faces)
    return verts, faces


def _repair(
    body: Body, values: np.ndarray, band: np.ndarray, lo: np.ndarray, spacing: float
) -> int:
    """Evaluate every guessed node next to a sign change, until none is left (in place).

    The field is only a near-distance away from the surface (the ellipsoid bound,
    blends), so a node outside the band may carry the wrong sign; a sign change
    touching such a node is where the surface really is. Returns the number of
    extra evaluations.
    """
    extra = 0
    for _ in range(20):
        neg = values < 0
        todo = np.zeros_like(band)
        for axis in range(3):
            change = np.diff(neg, axis=axis)
            a = [slice(None)] * 3
            b = [slice(None)] * 3
            a[axis] = slice(0, -1)
            b[axis] = slice(1, None)
            todo[tuple(a)] |= change & ~band[tuple(a)]
            todo[tuple(b)] |= change & ~band[tuple(b)]
        idx = np.nonzero(todo)
        if len(idx[0]) == 0:
            break
        pts = lo + spacing * np.column_stack(idx).astype(np.float64)
        values[idx] = body.sdf(pts).astype(np.float32)
        band |= todo
        extra += len(idx[0])
    return extra


def _largest_component(verts: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Keep the largest connected piece (drops specks a blend may leave)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(verts)
    rows = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2]])
    cols = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0]])
    graph = coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(n, n))
    count, comp = connected_components(graph, directed=False)
    if count <= 1:
        return verts, faces
    sizes = np.bincount(comp)
    keep_comp = int(np.argmax(sizes))
    keep = comp == keep_comp
    log.debug("dropping %d small surface pieces (%d vertices)", count - 1, int((~keep).sum()))
    remap = np.full(n, -1, dtype=np.int64)
    remap[keep] = np.arange(int(keep.sum()))
    faces = remap[faces]
    faces = faces[np.all(faces >= 0, axis=1)]
    return verts[keep], faces
