"""viewer.camera: projection, unprojection and click picking (pure numpy)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from viewer.camera import camera_axes, pick_point, project, unproject


def _camera(seed: int, width: int = 640, height: int = 480):
    rng = np.random.default_rng(seed)
    f = height / 2 / np.tan(np.radians(30))
    intrinsic = np.array([[f, 0, width / 2 - 0.5], [0, f, height / 2 - 0.5], [0, 0, 1.0]])
    rot = Rotation.random(random_state=seed).as_matrix()
    extrinsic = np.eye(4)
    extrinsic[:3, :3] = rot
    extrinsic[:3, 3] = rng.normal(size=3) + [0, 0, 5]
    return intrinsic, extrinsic


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), depth=st.floats(0.01, 100.0))
def test_unproject_then_project_returns_the_pixels(seed, depth):
    intrinsic, extrinsic = _camera(seed)
    uv = np.random.default_rng(seed).uniform([0, 0], [640, 480], size=(20, 2))
    world = unproject(uv, depth, intrinsic, extrinsic)
    back, z = project(world, intrinsic, extrinsic)
    np.testing.assert_allclose(back, uv, atol=1e-6 * max(1.0, depth))
    np.testing.assert_allclose(z, depth, rtol=1e-9)


def test_project_marks_points_behind_the_camera():
    intrinsic, extrinsic = np.eye(3), np.eye(4)
    uv, depth = project(np.array([[0.0, 0.0, 2.0], [0.0, 0.0, -2.0]]), intrinsic, extrinsic)
    assert np.all(np.isfinite(uv[0])) and np.all(np.isnan(uv[1]))
    assert depth.tolist() == [2.0, -2.0]


def test_camera_axes_are_the_rows_of_the_rotation():
    _, extrinsic = _camera(3)
    right, down, forward = camera_axes(extrinsic)
    np.testing.assert_allclose(np.cross(right, down), forward, atol=1e-12)
    # a point ahead of the camera along `forward` projects to the image centre
    intrinsic, _ = _camera(3)
    eye = -extrinsic[:3, :3].T @ extrinsic[:3, 3]
    uv, depth = project(eye + 3.0 * forward, intrinsic, extrinsic)
    np.testing.assert_allclose(uv[0], intrinsic[:2, 2], atol=1e-9)
    assert depth[0] > 0


def _slab_camera():
    """Camera at z = +10 looking down -z (image x along world x, image y along -y)."""
    f = 500.0
    intrinsic = np.array([[f, 0, 319.5], [0, f, 239.5], [0, 0, 1]])
    extrinsic = np.diag([1.0, -1.0, -1.0, 1.0])
    extrinsic[2, 3] = 10.0
    return intrinsic, extrinsic


def test_pick_point_takes_the_front_surface_not_the_back():
    rng = np.random.default_rng(0)
    front = np.c_[rng.uniform(-1, 1, (2000, 2)), np.full(2000, 1.0)]  # nearer the camera
    back = np.c_[rng.uniform(-1, 1, (2000, 2)), np.full(2000, -1.0)]
    points = np.concatenate([back, front])
    intrinsic, extrinsic = _slab_camera()
    for pixel in [(319.5, 239.5), (300.0, 250.0), (350.0, 200.0)]:
        index = pick_point(points, pixel, intrinsic, extrinsic, radius_px=8)
        assert index >= 2000, "picked a point on the hidden back sheet"
        uv, _ = project(points[index], intrinsic, extrinsic)
        # nearest to the click among the front sheet's candidates
        uv_all, _ = project(front, intrinsic, extrinsic)
        d_all = np.linalg.norm(uv_all - pixel, axis=1)
        assert np.linalg.norm(uv[0] - pixel) == d_all.min()


def test_pick_point_misses_and_ignores_nan_points():
    intrinsic, extrinsic = _slab_camera()
    points = np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0], [5.0, 5.0, 0.0]])
    assert pick_point(points, (319.5, 239.5), intrinsic, extrinsic) == 0
    assert pick_point(points, (10.0, 10.0), intrinsic, extrinsic) == -1
    assert pick_point(np.full((3, 3), np.nan), (319.5, 239.5), intrinsic, extrinsic) == -1
    # a point behind the camera is never picked, even where it would project
    assert pick_point(np.array([[0.0, 0.0, 20.0]]), (319.5, 239.5), intrinsic, extrinsic) == -1
