"""pcseg.frame: guessing units and the up axis from a body's geometry."""

from __future__ import annotations

import numpy as np
import pytest

from pcseg.frame import UNIT_SCALES, guess_units, guess_up_axis, robust_extent

#: rotations taking the Z-up body (arms along X) to each convention
Z_TO_Y_UP = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=float)  # z -> y, y -> -z
Z_TO_X_UP = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=float)  # z -> x, x -> -z


def test_robust_extent_ignores_a_far_outlier(body_points):
    extent = robust_extent(body_points)
    with_outlier = np.vstack([body_points, [[50.0, -80.0, 300.0]]])
    np.testing.assert_allclose(robust_extent(with_outlier), extent, rtol=0.02)
    assert np.ptp(with_outlier, axis=0).max() > 100  # the plain extent would be fooled
    assert extent.shape == (3,) and 1.5 < extent[2] < 1.8


@pytest.mark.parametrize("units", ["m", "cm", "mm"])
@pytest.mark.parametrize("height", [1.1, 1.75, 2.0])
def test_guess_units(units, height, make_body_cloud):
    points = make_body_cloud(height=height) / UNIT_SCALES[units]
    assert guess_units(points) == units
    assert guess_units(points + 1234.5 / UNIT_SCALES[units]) == units  # position does not matter


@pytest.mark.parametrize("scale", [1e-5, 1e4])
def test_implausible_size_gives_no_units(scale, body_points):
    assert guess_units(body_points * scale) is None


@pytest.mark.parametrize("arms", ["t", "down"])
def test_z_up_body(arms, make_body_cloud):
    points = make_body_cloud(arms=arms)
    assert guess_up_axis(points) == "z"
    assert guess_up_axis(points * 1000 + 5000) == "z"  # millimetres, off the origin


@pytest.mark.parametrize("arms", ["t", "down"])
def test_y_up_body(arms, make_body_cloud):
    points = make_body_cloud(arms=arms) @ Z_TO_Y_UP.T
    assert guess_up_axis(points) == "y"


def test_x_up_body_arms_down(make_body_cloud):
    points = make_body_cloud(arms="down") @ Z_TO_X_UP.T
    assert guess_up_axis(points) == "x"


def test_up_axis_ignores_point_order(body_points, rng):
    assert guess_up_axis(body_points[rng.permutation(len(body_points))]) == guess_up_axis(
        body_points
    )


def test_perpendicular_unit_drops_the_axis_part_and_normalises():
    from pcseg.frame import perpendicular_unit

    out = perpendicular_unit(np.array([2.0, 0.0, 3.0]), np.array([0.0, 0.0, 5.0]))
    assert np.allclose(out, [1.0, 0.0, 0.0])
    tilted = perpendicular_unit(np.array([0.0, 1.0, 1.0]), np.array([0.0, 1.0, 0.0]))
    assert np.allclose(tilted, [0.0, 0.0, 1.0])
    assert np.array_equal(
        perpendicular_unit(np.array([0, 0, 2.0]), np.array([0, 0, 1.0])), np.zeros(3)
    )


def test_elevation_is_the_angle_above_the_plane_normal_to_the_axis():
    from pcseg.frame import elevation

    assert np.isclose(elevation(np.array([1.0, 0, 1.0]), np.array([0, 0, 2.0])), np.pi / 4)
    assert np.isclose(elevation(np.array([0, 0, -3.0]), np.array([0, 0, 1.0])), -np.pi / 2)
    assert elevation(np.zeros(3), np.array([0, 0, 1.0])) == 0.0
