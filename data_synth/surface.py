"""Extract the body's surface as a triangle mesh (coarse-to-fine marching cubes).

The body's field is evaluated on a coarse grid first; only fine-grid nodes
near the coarse surface (a narrow band) are evaluated exactly, the rest take
the coarse sign. scikit-image's marching cubes then runs inside that band.
"""

from __future__ import annotations

import logging

import numpy as np

from .body import Body

__all__ = ["extract_mesh"]

log = logging.getLogger(__name__)

#: fine grid step as a fraction of stature (7 mm for a 1.75 m person).
DEFAULT_STEP = 0.004
_REFINE = 4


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
    nc = np.ceil((hi - lo) / coarse).astype(int) + 1
    axes_c = [lo[i] + coarse * np.arange(nc[i]) for i in range(3)]
    grid_c = np.stack(np.meshgrid(*axes_c, indexing="ij"), axis=-1).reshape(-1, 3)
    values_c = body.sdf(grid_c).reshape(nc)
    near_c = np.abs(values_c) < 1.4 * coarse
    # every coarse cell whose corners change sign holds surface, whatever the field's accuracy
    for axis in range(3):
        change = np.diff(np.signbit(values_c), axis=axis)
        lo_side = [slice(None)] * 3
        hi_side = [slice(None)] * 3
        lo_side[axis] = slice(0, -1)
        hi_side[axis] = slice(1, None)
        near_c[tuple(lo_side)] |= change
        near_c[tuple(hi_side)] |= change
    nf = (nc - 1) * _REFINE + 1
    nearest = [np.minimum((np.arange(nf[i]) + _REFINE // 2) // _REFINE, nc[i] - 1) for i in range(3)]
    band = near_c[np.ix_(*nearest)]
    volume = np.where(values_c[np.ix_(*nearest)] < 0, -coarse, coarse).astype(np.float32)
    idx = np.nonzero(band)
    pts = lo + fine * np.column_stack(idx).astype(np.float64)
    volume[idx] = body.sdf(pts).astype(np.float32)
    log.debug("surface grid %s, %d band nodes of %d", tuple(nf), len(pts), volume.size)
    verts, faces, _normals, _values = marching_cubes(
        volume, level=0.0, spacing=(fine, fine, fine), mask=band, allow_degenerate=False
    )
    verts = verts.astype(np.float64) + lo
    faces = faces.astype(np.int64)
    verts, faces = _largest_component(verts, faces)
    return verts, faces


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
