"""data_synth.frames: facing, placement, up axis and units are one proper similarity."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from data_synth.frames import UP_ROTATION, OutputFrame
from pcseg.errors import InputError


@settings(max_examples=30, deadline=None)
@given(st.floats(0, 360), st.sampled_from(["z", "y"]), st.sampled_from(["m", "mm"]))
def test_output_frame_is_a_proper_similarity(facing, up, units):
    frame = OutputFrame(
        facing_deg=facing,
        origin=np.array([0.1, -0.2, 0.05]),
        shift=np.array([0.3, -0.1]),
        units=units,
        up=up,
    )
    r = frame.rotation
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)  # never a mirror: left stays left
    p = np.random.default_rng(0).normal(size=(20, 3))
    out = frame.points(p)
    # points move as the rotated, scaled canonical offsets
    np.testing.assert_allclose(
        out - frame.points(np.zeros((1, 3))), frame.scale * (p @ r.T), atol=1e-9
    )
    up_vec, forward = frame.vector([0, 0, 1]), frame.vector([0, 1, 0])
    np.testing.assert_allclose(up_vec, [0, 0, 1] if up == "z" else [0, 1, 0], atol=1e-12)
    # the canonical left (-x) lands on up x forward
    np.testing.assert_allclose(frame.vector([-1, 0, 0]), np.cross(up_vec, forward), atol=1e-12)
    # the floor (canonical origin height) lands at height 0 on the up axis
    assert frame.points(frame.origin[None])[0] @ up_vec == pytest.approx(0.0, abs=1e-9)


def test_facing_angle_is_measured_from_x_towards_y():
    frame = OutputFrame(facing_deg=0.0, origin=np.zeros(3), shift=np.zeros(2))
    np.testing.assert_allclose(frame.vector([0, 1, 0]), [1, 0, 0], atol=1e-12)
    frame = OutputFrame(facing_deg=90.0, origin=np.zeros(3), shift=np.zeros(2))
    np.testing.assert_allclose(frame.vector([0, 1, 0]), [0, 1, 0], atol=1e-12)


def test_y_up_is_x_z_minus_y():
    np.testing.assert_array_equal(UP_ROTATION["y"] @ [1.0, 2.0, 3.0], [1.0, 3.0, -2.0])


def test_bad_frame_options():
    with pytest.raises(InputError, match="units"):
        OutputFrame(0.0, np.zeros(3), np.zeros(2), units="in")
    with pytest.raises(InputError, match="up"):
        OutputFrame(0.0, np.zeros(3), np.zeros(2), up="x")
