"""Pinhole camera arithmetic of the legacy Open3D window, in pure numpy.

Open3D's legacy :class:`~open3d.visualization.ViewControl` reports its camera
as a pinhole: an intrinsic matrix ``K`` (pixels; ``x`` right, ``y`` down) and
a world-to-camera ``extrinsic`` (camera ``z`` forward). Projecting points,
unprojecting pixels (for the overlay drawn in front of the scene) and picking
the point under a click all follow from those two matrices.
"""

from __future__ import annotations

import numpy as np

__all__ = ["project", "unproject", "camera_axes", "pick_point"]


def project(
    points: np.ndarray, intrinsic: np.ndarray, extrinsic: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Project world points to pixels.

    Parameters
    ----------
    points : (n, 3) float
        World coordinates.
    intrinsic : (3, 3) float
        Pinhole matrix ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` in pixels.
    extrinsic : (4, 4) float
        World-to-camera transform (camera ``z`` looks forward, ``y`` down).

    Returns
    -------
    uv : (n, 2) float
        Pixel coordinates (column, row); NaN for points behind the camera.
    depth : (n,) float
        Camera-frame ``z`` of each point (positive in front of the camera).
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    cam = points @ extrinsic[:3, :3].T + extrinsic[:3, 3]
    depth = cam[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uvw = cam @ np.asarray(intrinsic, dtype=np.float64).T
        uv = uvw[:, :2] / uvw[:, 2:3]
    uv[depth <= 0] = np.nan
    return uv, depth


def unproject(
    uv: np.ndarray, depth: float | np.ndarray, intrinsic: np.ndarray, extrinsic: np.ndarray
) -> np.ndarray:
    """World points that project to pixels ``uv`` at camera depth ``depth``.

    Parameters
    ----------
    uv : (n, 2) float
        Pixel coordinates (column, row).
    depth : float or (n,) float
        Camera-frame ``z`` of each point, > 0.
    intrinsic : (3, 3) float
    extrinsic : (4, 4) float

    Returns
    -------
    points : (n, 3) float
        World coordinates; :func:`project` maps them back to ``uv``.
    """
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    depth = np.broadcast_to(np.asarray(depth, dtype=np.float64), (len(uv),))
    fx, fy = intrinsic[0, 0], intrinsic[1, 1]
    cx, cy = intrinsic[0, 2], intrinsic[1, 2]
    cam = np.stack([(uv[:, 0] - cx) * depth / fx, (uv[:, 1] - cy) * depth / fy, depth], axis=1)
    rot, trans = extrinsic[:3, :3], extrinsic[:3, 3]
    return (cam - trans) @ rot  # rot is orthonormal: inverse = transpose


def camera_axes(extrinsic: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The camera's right, down and forward directions in world coordinates.

    Returns
    -------
    right, down, forward : (3,) float
        Unit vectors.
    """
    rot = np.asarray(extrinsic, dtype=np.float64)[:3, :3]
    return rot[0].copy(), rot[1].copy(), rot[2].copy()


def pick_point(
    points: np.ndarray,
    pixel: tuple[float, float],
    intrinsic: np.ndarray,
    extrinsic: np.ndarray,
    radius_px: float = 8.0,
    depth_tolerance: float | None = None,
) -> int:
    """The visible point under a click.

    Among the points projecting within ``radius_px`` of ``pixel``, keep those
    at most ``depth_tolerance`` behind the front-most one (the surface the
    user sees, not the back of the body) and return the one nearest the click.

    Parameters
    ----------
    points : (n, 3) float
        World coordinates; NaN rows are never picked.
    pixel : (2,) float
        Click position (column, row) in window pixels.
    intrinsic : (3, 3) float
    extrinsic : (4, 4) float
    radius_px : float
        Search radius around the click, in pixels.
    depth_tolerance : float, optional
        Depth slab kept behind the front-most candidate, in world units;
        default 2 % of the cloud's bounding-box diagonal.

    Returns
    -------
    index : int
        Index of the picked point, or -1 when no point is near the click.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    finite = np.all(np.isfinite(points), axis=1)
    if not finite.any():
        return -1
    if depth_tolerance is None:
        span = np.ptp(points[finite], axis=0)
        depth_tolerance = 0.02 * float(np.linalg.norm(span)) or 1e-9
    uv, depth = project(points, intrinsic, extrinsic)
    dist = np.linalg.norm(uv - np.asarray(pixel, dtype=np.float64), axis=1)
    near = finite & (depth > 0) & (dist <= radius_px)
    if not near.any():
        return -1
    front = depth[near].min()
    candidates = np.flatnonzero(near & (depth <= front + depth_tolerance))
    return int(candidates[np.argmin(dist[candidates])])
