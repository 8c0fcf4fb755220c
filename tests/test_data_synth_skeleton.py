"""data_synth.skeleton: kinematics keep bone lengths, IK reaches, sides are right."""

from __future__ import annotations

import numpy as np
import pytest

from data_synth.anthropometry import PROPORTIONS, BodyShape
from data_synth.body import build_body
from data_synth.poses import POSES, pose_spec
from data_synth.skeleton import lean, two_bone_ik

SHAPE = BodyShape(stature_m=1.8)


@pytest.mark.parametrize("pose", POSES)
def test_bone_lengths_are_the_table_for_every_pose(pose):
    sk = build_body(SHAPE, pose_spec(pose, np.random.default_rng(4))).skeleton
    j, h = sk.joints, sk.stature
    for side in ("left", "right"):
        assert np.linalg.norm(j[f"elbow_{side}"] - j[f"shoulder_{side}"]) == pytest.approx(
            PROPORTIONS["upper_arm"] * h, rel=1e-6
        )
        assert np.linalg.norm(j[f"wrist_{side}"] - j[f"elbow_{side}"]) == pytest.approx(
            PROPORTIONS["forearm"] * h, rel=1e-6
        )
        assert np.linalg.norm(j[f"knee_{side}"] - j[f"hip_{side}"]) == pytest.approx(
            PROPORTIONS["thigh"] * h, rel=1e-6
        )
        assert np.linalg.norm(j[f"ankle_{side}"] - j[f"knee_{side}"]) == pytest.approx(
            PROPORTIONS["shank"] * h, rel=1e-6
        )
        for key in ("hand", "palm", "thumb", "foot"):
            assert np.linalg.norm(sk.dirs[f"{key}_{side}"]) == pytest.approx(1.0)
        assert abs(sk.dirs[f"hand_{side}"] @ sk.dirs[f"palm_{side}"]) < 1e-9
    # the person's left is -x in the canonical frame (facing +y, z up)
    assert j["shoulder_left"][0] < j["neck_base"][0] < j["shoulder_right"][0]
    assert j["hip_left"][0] < j["hip_right"][0]
    assert j["pelvis"][2] < j["waist"][2] < j["neck_base"][2] < j["head"][2]


def test_thumbs_point_away_from_the_body_in_the_anatomical_position():
    sk = build_body(SHAPE, pose_spec("t_pose", np.random.default_rng(0))).skeleton
    # T-pose, palms down: thumbs point forward on both hands
    assert sk.dirs["thumb_left"][1] > 0.8 and sk.dirs["thumb_right"][1] > 0.8


def test_two_bone_ik_reaches_and_bends_towards_the_pole():
    root, target = np.zeros(3), np.array([0.3, 0.1, -0.2])
    mid, end = two_bone_ik(root, target, 0.3, 0.25, np.array([0.0, -1.0, 0.0]))
    np.testing.assert_allclose(end, target, atol=1e-12)
    assert np.linalg.norm(mid - root) == pytest.approx(0.3)
    assert np.linalg.norm(end - mid) == pytest.approx(0.25)
    assert mid[1] < 0
    # out of reach: the chain straightens towards the target
    mid, end = two_bone_ik(root, np.array([2.0, 0, 0]), 0.3, 0.25, np.array([0, 0, 1.0]))
    assert np.linalg.norm(end) == pytest.approx(0.55, abs=1e-3) and end[0] > 0.549


def test_lean_tips_up_towards_forward():
    r = lean(30.0)
    np.testing.assert_allclose(r @ [0, 0, 1], [0, np.sin(np.radians(30)), np.cos(np.radians(30))])
    assert np.linalg.det(r) == pytest.approx(1.0)
