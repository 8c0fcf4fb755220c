"""Level-set rings of a distance field."""

import numpy as np
import pytest

from pcseg.levelsets import bend_angles, first_jump, level_set_rings, spreading_onset


def tube_then_ball(step=0.005):
    """A thin tube (radius 3 cm, 50 cm long) ending in a wide drum (radius 15 cm)."""
    theta = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    z = np.arange(0, 0.8, step)
    t, zz = np.meshgrid(theta, z)
    r = np.where(zz < 0.5, 0.03, 0.15)
    pts = np.column_stack(
        [r.ravel() * np.cos(t.ravel()), r.ravel() * np.sin(t.ravel()), zz.ravel()]
    )
    return pts


def test_rings_of_a_tube_have_its_radius_and_axis():
    pts = tube_then_ball()
    rings = level_set_rings(pts, pts[:, 2], 0.02, 0.8)
    assert len(rings.distance) == 40
    # ring radius: the tube radius, a little more for the ring's own width
    assert rings.radii[:20] == pytest.approx(0.03, rel=0.03)
    assert np.allclose(rings.centres[:20, :2], 0.0, atol=1e-9)
    assert rings.counts.sum() == len(pts)
    assert np.array_equal(
        rings.members(3), np.flatnonzero((pts[:, 2] >= 0.06) & (pts[:, 2] < 0.08))
    )


def test_unreachable_and_far_points_are_in_no_ring():
    pts = tube_then_ball()
    d = pts[:, 2].copy()
    d[:10] = np.inf
    rings = level_set_rings(pts, d, 0.02, 0.4)
    assert np.all(rings.bins[:10] == -1)
    assert np.all(rings.bins[pts[:, 2] >= 0.4] == -1)
    assert rings.counts.sum() == np.count_nonzero(np.isfinite(d) & (d < 0.4))


def test_first_jump_finds_where_the_tube_meets_the_drum():
    pts = tube_then_ball()
    rings = level_set_rings(pts, pts[:, 2], 0.02, 0.8)
    assert first_jump(rings.radii, 5, 1.7) == 25  # ring 25 starts at z = 0.50
    assert first_jump(rings.radii[:25], 5, 1.7) is None


def test_bend_angle_of_an_elbow():
    straight = np.column_stack([np.arange(10.0), np.zeros(10), np.zeros(10)])
    assert np.nanmax(bend_angles(straight, 2)) == pytest.approx(0.0, abs=1e-9)
    bent = np.vstack(
        [straight[:5], np.column_stack([np.full(5, 4.0), np.arange(1.0, 6.0), np.zeros(5)])]
    )
    angles = bend_angles(bent, 2)
    assert np.nanargmax(angles) == 4
    assert np.degrees(np.nanmax(angles)) == pytest.approx(90.0, abs=1e-6)


def test_a_spreading_that_shrinks_back_is_a_joint_not_the_torso():
    # a limb of radius 5 cm; rings fan out round a bent knee (rings 20-26) and
    # narrow again on the thigh; from ring 34 on they spread onto the torso
    radii = np.full(60, 0.05)
    radii[20:27] = [0.06, 0.075, 0.09, 0.10, 0.11, 0.11, 0.10]
    radii[27:34] = 0.065
    radii[34:] = 0.065 + 0.5 * 0.02 * np.arange(1, 27)
    assert spreading_onset(radii, 0.02, 5) in (19, 20)
    assert spreading_onset(radii, 0.02, 5, relapse=0.7) in (33, 34)
