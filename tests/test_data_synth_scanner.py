"""data_synth.scanner: only visible surface is captured, with noise, floor and outliers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay, cKDTree

from data_synth.anthropometry import BodyShape
from data_synth.body import build_body
from data_synth.poses import pose_spec
from data_synth.scanner import BODY, FLOOR, OUTLIER, ScannerSettings, scan_mesh
from data_synth.surface import extract_mesh

H = 1.7


@pytest.fixture(scope="module")
def mesh():
    body = build_body(BodyShape(stature_m=H), pose_spec("arms_down", np.random.default_rng(0)))
    return extract_mesh(body)


def _distance_to_mesh(verts, faces, pts):
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(
        o3d.core.Tensor(verts.astype(np.float32)), o3d.core.Tensor(faces.astype(np.uint32))
    )
    return scene.compute_distance(o3d.core.Tensor(pts.astype(np.float32))).numpy()


def test_captured_points_are_on_the_visible_surface(mesh):
    verts, faces = mesh
    scan = scan_mesh(
        verts, faces, ScannerSettings(n_points=40_000, noise=0.001), np.random.default_rng(1), H
    )
    assert np.all(scan.kind == BODY)
    assert abs(len(scan.points) - 40_000) < 0.1 * 40_000
    assert _distance_to_mesh(verts, faces, scan.surface).max() < 1e-4
    # occlusion: what no camera sees is missing - the soles on the floor, deep folds -
    # while the open front and back are captured everywhere
    gap = cKDTree(scan.surface).query(verts)[0]
    assert (gap > 0.01).mean() > 0.01
    sole = verts[:, 2] < verts[:, 2].min() + 0.003
    assert (gap[sole] > 0.01).mean() > 0.9
    trunk = verts[(verts[:, 2] > 0.6 * H) & (verts[:, 2] < 0.75 * H) & (np.abs(verts[:, 0]) < 0.05)]
    front = trunk[trunk[:, 1] > np.percentile(trunk[:, 1], 80)]
    back = trunk[trunk[:, 1] < np.percentile(trunk[:, 1], 20)]
    seen = cKDTree(scan.surface)
    assert seen.query(front)[0].max() < 0.01 and seen.query(back)[0].max() < 0.01


def test_more_cameras_see_more(mesh):
    verts, faces = mesh
    unseen = []
    for n in (4, 8):
        scan = scan_mesh(
            verts, faces, ScannerSettings(n_cameras=n, n_points=30_000), np.random.default_rng(2), H
        )
        unseen.append((cKDTree(scan.surface).query(verts)[0] > 0.025).mean())
        assert set(np.unique(scan.camera)) == set(range(n + 1))  # every camera, plus the top one
    assert unseen[1] < unseen[0]


def test_noise_is_proportional_to_stature(mesh):
    verts, faces = mesh
    spreads = []
    for noise in (0.0005, 0.002):
        scan = scan_mesh(
            verts, faces, ScannerSettings(n_points=20_000, noise=noise), np.random.default_rng(3), H
        )
        spreads.append(np.linalg.norm(scan.points - scan.surface, axis=1).std())
    assert spreads[1] / spreads[0] == pytest.approx(4.0, rel=0.15)
    # depth noise of sigma plus a small sideways jitter: rms offset ~ sigma * sqrt(1 + 3 * 0.09)
    scan = scan_mesh(
        verts, faces, ScannerSettings(n_points=20_000, noise=0.001), np.random.default_rng(3), H
    )
    rms = np.sqrt((np.linalg.norm(scan.points - scan.surface, axis=1) ** 2).mean())
    assert rms == pytest.approx(0.001 * H * np.sqrt(1.27), rel=0.1)


def test_floor_and_outliers(mesh):
    verts, faces = mesh
    plain = scan_mesh(verts, faces, ScannerSettings(n_points=60_000), np.random.default_rng(4), H)
    scan = scan_mesh(
        verts,
        faces,
        ScannerSettings(n_points=60_000, floor=True, outliers=True),
        np.random.default_rng(4),
        H,
    )
    floor = scan.kind == FLOOR
    out = scan.kind == OUTLIER
    assert floor.sum() > 1000 and 10 <= out.sum() <= 0.011 * len(scan.points)
    np.testing.assert_allclose(scan.surface[floor, 2], verts[:, 2].min(), atol=1e-5)
    # the feet hide the floor beneath them: far fewer floor points in the footprints
    # than the floor's density would put there
    floor_xy = scan.surface[floor, :2]
    density = len(floor_xy) / np.prod(np.ptp(floor_xy, axis=0))
    sole = verts[verts[:, 2] < verts[:, 2].min() + 0.003]
    expected = inside = 0
    for foot in (sole[sole[:, 0] < 0, :2], sole[sole[:, 0] > 0, :2]):
        expected += density * ConvexHull(foot).volume
        inside += (Delaunay(foot).find_simplex(floor_xy) >= 0).sum()
    assert expected > 15
    assert inside < 0.15 * expected
    assert _distance_to_mesh(verts, faces, scan.points[out]).min() > 0.03 * H
    # the floor only adds points: the body points are the same ones
    np.testing.assert_array_equal(scan.surface[scan.kind == BODY], plain.surface)


def test_same_generator_state_same_scan(mesh):
    verts, faces = mesh
    a = scan_mesh(
        verts, faces, ScannerSettings(n_points=10_000, outliers=True), np.random.default_rng(5), H
    )
    b = scan_mesh(
        verts, faces, ScannerSettings(n_points=10_000, outliers=True), np.random.default_rng(5), H
    )
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.kind, b.kind)
