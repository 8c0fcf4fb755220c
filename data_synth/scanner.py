"""Simulated multi-camera depth scanner: what a body scanner would capture of a mesh.

Four to eight depth cameras stand around the person at random heights and
distances, plus one above, and cast one ray per pixel (Open3D's
``RaycastingScene``): only the first surface each ray meets is kept, so the
inner arms, the armpits and the insides of the legs come out with holes.
Grazing hits are dropped, each camera keeps its own share of points (uneven
density), and every point moves by Gaussian depth noise proportional to
stature. Floor points under the feet and sparse outliers are optional.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ._random import substreams

__all__ = ["ScanResult", "ScannerSettings", "scan_mesh"]

log = logging.getLogger(__name__)

#: what each scanned point is.
BODY, FLOOR, OUTLIER = 1, 2, 3

#: floor points are thinned this much more than body points.
FLOOR_RATE = 0.25


@dataclass(frozen=True)
class ScannerSettings:
    """Settings of the simulated scanner.

    Attributes
    ----------
    n_cameras : int
        Cameras around the person (4 to 8), plus one above.
    n_points : int
        Body points to keep in total (floor and outliers come on top).
    noise : float
        Depth noise standard deviation as a fraction of stature.
    floor : bool
        Capture a floor patch around the feet.
    outliers : bool
        Add sparse stray points away from the body.
    resolution : int
        Typical pixels across each camera's square image; each camera adapts it
        (0.5x to 2.5x) to how much of its view the body fills.
    """

    n_cameras: int = 6
    n_points: int = 50_000
    noise: float = 0.001
    floor: bool = False
    outliers: bool = False
    resolution: int = 360


@dataclass
class ScanResult:
    """Points captured by the scanner, canonical frame, metres.

    Attributes
    ----------
    surface : (n, 3) float
        Where each ray met the surface (no noise): for labelling.
    points : (n, 3) float
        The captured points (with noise).
    kind : (n,) int8
        BODY, FLOOR or OUTLIER per point.
    camera : (n,) int16
        Index of the camera that saw the point (-1 for outliers).
    cameras : (c, 3) float
        Camera positions; the last one is above the person.
    """

    surface: np.ndarray
    points: np.ndarray
    kind: np.ndarray
    camera: np.ndarray
    cameras: np.ndarray


def _camera_positions(
    rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, n: int, stature: float
) -> tuple[np.ndarray, np.ndarray]:
    centre = 0.5 * (lo + hi)
    az0 = rng.uniform(0, 2 * np.pi)
    eyes, targets = [], []
    for i in range(n):
        az = az0 + 2 * np.pi * i / n + rng.normal(0, 0.12)
        dist = rng.uniform(1.5, 2.4) * stature / 1.75 + 0.5 * max(hi[0] - lo[0], hi[1] - lo[1])
        height = lo[2] + rng.uniform(0.25, 0.85) * (hi[2] - lo[2])
        eyes.append([centre[0] + dist * np.cos(az), centre[1] + dist * np.sin(az), height])
        targets.append([centre[0], centre[1], centre[2] + rng.normal(0, 0.03) * stature])
    eyes.append(
        [
            centre[0] + rng.normal(0, 0.1),
            centre[1] + rng.normal(0, 0.1),
            hi[2] + rng.uniform(0.9, 1.5) * stature / 1.75,
        ]
    )
    targets.append([centre[0], centre[1], lo[2]])
    return np.asarray(eyes), np.asarray(targets)


def _fov(eye: np.ndarray, target: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """Field of view (degrees) that keeps the whole box in a square image."""
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    view = (target - eye) / np.linalg.norm(target - eye)
    rays = corners - eye
    cos = (rays @ view) / np.linalg.norm(rays, axis=1)
    half = np.degrees(np.arccos(np.clip(cos.min(), -1, 1)))
    return float(min(2.0 * half * 1.05, 120.0))


def scan_mesh(
    vertices: np.ndarray,
    faces: np.ndarray,
    settings: ScannerSettings,
    rng: np.random.Generator,
    stature: float,
) -> ScanResult:
    """Scan a body mesh standing on the plane ``z = vertices[:, 2].min()``.

    Parameters
    ----------
    vertices : (v, 3) float
        Canonical frame (``+z`` up), metres.
    faces : (f, 3) int
    settings : ScannerSettings
    rng : numpy Generator
        Drives camera placement, thinning, noise, floor and outliers.
    stature : float
        Metres; scales noise and camera distances.

    Returns
    -------
    scan : ScanResult
    """
    import open3d as o3d

    rng_cam, rng_keep, rng_noise, rng_floor, rng_out = substreams(rng, 5)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    floor_z = float(lo[2])
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(
        o3d.core.Tensor(vertices.astype(np.float32)), o3d.core.Tensor(faces.astype(np.uint32))
    )
    floor_half = rng_floor.uniform(0.35, 0.6) * stature
    if settings.floor:
        c = 0.5 * (lo + hi)
        quad = np.array(
            [
                [c[0] - floor_half, c[1] - floor_half, floor_z],
                [c[0] + floor_half, c[1] - floor_half, floor_z],
                [c[0] + floor_half, c[1] + floor_half, floor_z],
                [c[0] - floor_half, c[1] + floor_half, floor_z],
            ],
            dtype=np.float32,
        )
        scene.add_triangles(
            o3d.core.Tensor(quad),
            o3d.core.Tensor(np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32)),
        )
    eyes, targets = _camera_positions(rng_cam, lo, hi, settings.n_cameras, stature)
    weights = rng_cam.uniform(0.5, 1.5, len(eyes))
    sigma = settings.noise * stature
    hits_per_camera = []
    # enough pixels that every camera could deliver its share of the body points
    needed = 1.6 * settings.n_points / len(eyes)
    for i, (eye, target) in enumerate(zip(eyes, targets, strict=True)):
        up = [0.0, 1.0, 0.0] if i == len(eyes) - 1 else [0.0, 0.0, 1.0]
        fov = _fov(eye, target, lo, hi)
        probe = scene.create_rays_pinhole(
            fov_deg=fov, center=target.tolist(), eye=eye.tolist(), up=up, width_px=64, height_px=64
        )
        probe_hits = scene.cast_rays(probe)["geometry_ids"].numpy() == 0
        cover = max(float(probe_hits.mean()), 0.01)
        res = int(
            np.clip(
                np.sqrt(needed / (0.8 * cover)),
                0.5 * settings.resolution,
                2.5 * settings.resolution,
            )
            * rng_cam.uniform(0.9, 1.1)
        )
        rays = scene.create_rays_pinhole(
            fov_deg=fov,
            center=target.tolist(),
            eye=eye.tolist(),
            up=up,
            width_px=res,
            height_px=res,
        )
        hits = scene.cast_rays(rays)
        # random numbers per pixel, drawn whether or not the pixel hits: the body's points
        # do not depend on what else (a floor) is in the scene
        n_rays = res * res
        u_graze, u_thin = rng_keep.random((2, n_rays))
        depth = rng_noise.normal(0.0, sigma, n_rays)
        jitter = rng_noise.normal(0.0, 0.3 * sigma, (n_rays, 3))
        t = hits["t_hit"].numpy().ravel()
        ok = np.isfinite(t)
        r = rays.numpy().reshape(-1, 6)[ok].astype(np.float64)
        direction = r[:, 3:] / np.linalg.norm(r[:, 3:], axis=1, keepdims=True)
        normal = hits["primitive_normals"].numpy().reshape(-1, 3)[ok].astype(np.float64)
        geom = hits["geometry_ids"].numpy().ravel()[ok]
        cosine = np.abs(np.einsum("ij,ij->i", direction, normal))
        p = r[:, :3] + r[:, 3:] * t[ok, None].astype(np.float64)
        keep = u_graze[ok] < np.clip((cosine - 0.08) / 0.3, 0.0, 1.0)
        kind = np.where(geom == 0, BODY, FLOOR).astype(np.int8)
        noisy = p + direction * depth[ok, None] + jitter[ok]
        hits_per_camera.append((p[keep], noisy[keep], kind[keep], u_thin[ok][keep]))
    # thin each camera's share of body points to the target, unevenly
    n_body = sum(int((h[2] == BODY).sum()) for h in hits_per_camera)
    rate = min(1.0, settings.n_points / max(n_body, 1))
    mean_share = sum(weights[i] * (h[2] == BODY).sum() for i, h in enumerate(hits_per_camera))
    mean_share = mean_share / max(n_body, 1)
    surf, pts, kinds, cams = [], [], [], []
    for i, (p, noisy, kind, u) in enumerate(hits_per_camera):
        cam_rate = rate * weights[i] / mean_share * np.where(kind == FLOOR, FLOOR_RATE, 1.0)
        keep = u < np.clip(cam_rate, 0.0, 1.0)
        surf.append(p[keep])
        pts.append(noisy[keep])
        kinds.append(kind[keep])
        cams.append(np.full(int(keep.sum()), i, dtype=np.int16))
    surface = np.concatenate(surf)
    points = np.concatenate(pts)
    kind_a = np.concatenate(kinds)
    camera = np.concatenate(cams)
    if settings.outliers:
        n_out = int(rng_out.integers(max(10, len(points) // 500), max(11, len(points) // 100)))
        box_lo, box_hi = lo - 0.15 * stature, hi + 0.15 * stature
        box_lo[2] = floor_z + 0.01 * stature
        cand = rng_out.uniform(box_lo, box_hi, (n_out * 2, 3))
        dist = scene.compute_distance(o3d.core.Tensor(cand.astype(np.float32))).numpy()
        cand = cand[dist > 0.03 * stature][:n_out]
        surface = np.concatenate([surface, cand])
        points = np.concatenate([points, cand])
        kind_a = np.concatenate([kind_a, np.full(len(cand), OUTLIER, dtype=np.int8)])
        camera = np.concatenate([camera, np.full(len(cand), -1, dtype=np.int16)])
    log.debug(
        "scanned %d points (%d body) from %d cameras",
        len(points),
        int((kind_a == BODY).sum()),
        len(eyes),
    )
    return ScanResult(surface=surface, points=points, kind=kind_a, camera=camera, cameras=eyes)
