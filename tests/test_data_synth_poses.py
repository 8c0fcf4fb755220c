"""data_synth.poses: posture specs, jitter and the side convention."""

from __future__ import annotations

import numpy as np
import pytest

from data_synth.poses import POSES, SIDE_SIGN, pose_spec, to_body
from pcseg.errors import InputError


def test_left_is_up_cross_forward():
    up, forward = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    np.testing.assert_array_equal(to_body((1, 0, 0), "left"), np.cross(up, forward))
    np.testing.assert_array_equal(to_body((1, 0, 0), "right"), -np.cross(up, forward))
    assert SIDE_SIGN == {"left": -1.0, "right": 1.0}


@pytest.mark.parametrize("pose", POSES)
def test_jitter_is_small_and_seeded(pose):
    a = pose_spec(pose, np.random.default_rng(1))
    b = pose_spec(pose, np.random.default_rng(1))
    c = pose_spec(pose, np.random.default_rng(2))
    assert a == b
    assert a != c
    for side in ("left", "right"):
        assert abs(a.legs[side].flex - c.legs[side].flex) < 25
        if pose != "arm_raised":  # the raised side is random
            cos = np.dot(a.arms[side].upper, c.arms[side].upper)
            assert cos > np.cos(np.radians(30))
        assert np.linalg.norm(a.arms[side].upper) == pytest.approx(1.0)


def test_arm_raised_raises_one_arm_either_side():
    raised = set()
    for seed in range(12):
        spec = pose_spec("arm_raised", np.random.default_rng(seed))
        ups = {side: spec.arms[side].upper[2] for side in ("left", "right")}
        assert sorted(ups.values())[0] < -0.8 and sorted(ups.values())[1] > 0.8
        raised.add(max(ups, key=ups.get))
    assert raised == {"left", "right"}


def test_unknown_pose():
    with pytest.raises(InputError, match="unknown pose"):
        pose_spec("handstand", np.random.default_rng(0))
