"""data_synth.body: the implicit body - blends, hands, feet, face."""

from __future__ import annotations

import numpy as np
import pytest

from data_synth.anthropometry import BodyShape
from data_synth.body import HAND_REACH, SEGMENTS, build_body, waist_axis
from data_synth.poses import POSES, pose_spec


@pytest.fixture(scope="module")
def t_pose():
    return build_body(BodyShape(stature_m=1.75), pose_spec("t_pose", np.random.default_rng(0)))


@pytest.mark.parametrize("pose", POSES)
def test_joints_are_inside_the_body(pose):
    body = build_body(
        BodyShape(stature_m=1.7, girth=0.8), pose_spec(pose, np.random.default_rng(2))
    )
    j = body.skeleton.joints
    inside = ["pelvis", "waist", "chest", "neck_base", "head"] + [
        f"{k}_{s}"
        for k in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle")
        for s in ("left", "right")
    ]
    d = body.sdf(np.array([j[k] for k in inside]))
    assert np.all(d < -0.005), dict(zip(inside, d.round(3), strict=True))


def test_segment_fields_have_one_column_each(t_pose):
    pts = np.random.default_rng(0).uniform(-1, 1, (50, 3))
    assert t_pose.segment_sdfs(pts).shape == (50, len(SEGMENTS))


def test_armpit_and_crotch_are_concave_blends(t_pose):
    j = t_pose.skeleton.joints
    h = t_pose.shape.stature_m
    # a point in the armpit's corner: below the shoulder, outside the chest and the arm
    for side, s in (("left", -1), ("right", 1)):
        corner = j[f"shoulder_{side}"] + np.array([s * 0.01, 0.0, -0.045]) * h
        plain = t_pose.segment_sdfs(corner[None]).min()
        assert t_pose.sdf(corner[None])[0] < plain - 0.001  # the blend fills the crease
    crotch = 0.5 * (j["hip_left"] + j["hip_right"]) - np.array([0, 0, 0.07]) * h
    assert t_pose.sdf(crotch[None])[0] < t_pose.segment_sdfs(crotch[None]).min()


def test_hands_feet_and_face_have_front_back_cues(t_pose):
    sk = t_pose.skeleton
    h = sk.stature
    for side in ("left", "right"):
        wrist, hand = sk.joints[f"wrist_{side}"], sk.dirs[f"hand_{side}"]
        tip = wrist + hand * HAND_REACH * h
        assert t_pose.sdf((tip - hand * 0.01 * h)[None])[0] < 0
        assert t_pose.sdf((tip + hand * 0.01 * h)[None])[0] > 0
        # the thumb sticks out on one side of the palm only
        thumb = sk.dirs[f"thumb_{side}"]
        probe = wrist + hand * 0.04 * h
        assert (
            t_pose.sdf((probe + thumb * 0.03 * h)[None])[0]
            < t_pose.sdf((probe - thumb * 0.03 * h)[None])[0]
        )
        # feet reach forward from the ankle much more than backward
        ankle = sk.joints[f"ankle_{side}"]
        low = ankle - np.array([0, 0, 0.02]) * h
        front = low + np.array([0, 0.1, 0]) * h
        back = low - np.array([0, 0.05, 0]) * h
        assert t_pose.sdf(front[None])[0] < 0 < t_pose.sdf(back[None])[0]
    head = sk.joints["head"]
    nose = head + sk.dirs["head_forward"] * 0.06 * h - sk.dirs["neck_up"] * 0.008 * h
    occiput = head - sk.dirs["head_forward"] * 0.06 * h - sk.dirs["neck_up"] * 0.008 * h
    assert t_pose.sdf(nose[None])[0] < 0 < t_pose.sdf(occiput[None])[0]


@pytest.mark.parametrize("sex, girth", [("female", 0.85), ("male", 1.0), ("male", 1.4)])
def test_natural_waist_is_the_narrowest_torso_section(sex, girth):
    body = build_body(
        BodyShape(stature_m=1.7, sex=sex, girth=girth),
        pose_spec("a_pose", np.random.default_rng(1)),
    )
    h = body.shape.stature_m
    axis = waist_axis(body.skeleton)
    waist = body.natural_waist
    assert body.sdf(waist[None])[0] < -0.03 * h  # a section centre, deep inside

    def section_area(centre):
        u = np.cross(axis, [1.0, 0.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(axis, u)
        g = np.arange(-0.2 * h, 0.2 * h, 0.005 * h)
        gu, gv = (x.ravel() for x in np.meshgrid(g, g))
        pts = centre + gu[:, None] * u + gv[:, None] * v
        return int((body.segments["torso"].sdf(pts) < 0).sum())

    here = section_area(waist)
    # the hips below and the chest above are wider
    for offset in (-0.06, 0.10):
        assert section_area(waist + offset * h * axis) > 1.05 * here, offset
    # between the pelvis and the ribs, not at either end of the searched band
    rise = (waist - body.skeleton.joints["waist"]) @ axis / h
    assert -0.03 < rise < 0.07
