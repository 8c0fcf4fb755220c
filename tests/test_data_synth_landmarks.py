"""data_synth.landmarks: each landmark lies where its name says, in every posture."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from data_synth.anthropometry import BodyShape
from data_synth.body import build_body
from data_synth.labels import label_points
from data_synth.landmarks import boundary_midpoints, compute_landmarks
from data_synth.poses import POSES, pose_spec
from data_synth.surface import DEFAULT_STEP, extract_mesh
from pcseg.parts import LANDMARK_KEYS

SHAPES = [BodyShape(stature_m=1.6, sex="female", girth=1.3), BodyShape(stature_m=1.85, girth=0.85)]


@pytest.fixture(scope="module", params=POSES)
def posed(request):
    i = POSES.index(request.param)
    shape = SHAPES[i % 2]
    body = build_body(shape, pose_spec(request.param, np.random.default_rng(20 + i)))
    verts, faces = extract_mesh(body)
    labels = label_points(body, verts)
    return request.param, body, verts, faces, labels, compute_landmarks(body, verts, faces, labels)


def test_all_thirteen(posed):
    *_, lm = posed
    assert list(lm) == list(LANDMARK_KEYS)
    assert all(v.shape == (3,) and np.all(np.isfinite(v)) for v in lm.values())


def test_surface_landmarks_are_on_the_surface(posed):
    pose, body, verts, _, _, lm = posed
    h = body.shape.stature_m
    tree = cKDTree(verts)
    for key in ("fp1", "fp3", "fp4", "fp6", "fp7", "fp9", "fp11"):
        assert tree.query(lm[key])[0] < DEFAULT_STEP * h, key  # a mesh vertex or edge midpoint
        assert abs(body.sdf(lm[key][None])[0]) < DEFAULT_STEP * h, key
    for key in ("fp2", "fp5", "fp8", "fp10", "fp12", "fp13"):
        assert body.sdf(lm[key][None])[0] < -0.01 * h, key  # joint centres: inside


def test_hands_and_feet_are_the_extremities(posed):
    pose, body, verts, _, labels, lm = posed
    h = body.shape.stature_m
    for tip, joint, part in (("fp1", "fp2", 1), ("fp4", "fp5", 3)):
        reach = np.linalg.norm(verts[labels == part] - lm[joint], axis=1).max()
        assert np.linalg.norm(lm[tip] - lm[joint]) > 0.97 * reach, (pose, tip)
    # feet rest near the floor pointing forward (+y): the toe tip is the foot's front
    for tip, side, part in (("fp7", "left", 5), ("fp9", "right", 7)):
        ankle = body.skeleton.joints[f"ankle_{side}"]
        foot = verts[(labels == part) & (verts[:, 2] < ankle[2] + 0.03 * h)]
        assert lm[tip][1] > foot[:, 1].max() - 0.01 * h, (pose, tip)
        assert lm[tip][2] < ankle[2] + 0.03 * h


def test_joints_sit_in_the_cut_between_their_parts(posed):
    pose, body, verts, faces, labels, lm = posed
    h = body.shape.stature_m
    j = body.skeleton.joints
    for key, a, b, radius, (root, end) in (
        ("fp2", 1, 2, 0.035, ("shoulder_left", "wrist_left")),
        ("fp5", 3, 4, 0.035, ("shoulder_right", "wrist_right")),
        ("fp8", 5, 6, 0.05, ("hip_left", "ankle_left")),
        ("fp10", 7, 8, 0.05, ("hip_right", "ankle_right")),
    ):
        ring = boundary_midpoints(verts, faces, labels, a, b)
        assert len(ring) > 10, (pose, key)
        # the cut bisects the bend: a bent joint's cut is longer by 1 / cos(bend / 2)
        u, w = lm[key] - j[root], j[end] - lm[key]
        bend = np.arccos(np.clip(u @ w / np.linalg.norm(u) / np.linalg.norm(w), -1, 1))
        limit = radius * h * body.shape.girth / np.cos(bend / 2)
        assert np.linalg.norm(ring - lm[key], axis=1).max() < limit, (pose, key)


def test_underarms_perineum_waist_and_neck(posed):
    pose, body, verts, faces, labels, lm = posed
    h = body.shape.stature_m
    j = body.skeleton.joints
    for key, upper, side in (("fp3", 2, "left"), ("fp6", 4, "right")):
        ring = boundary_midpoints(verts, faces, labels, upper, 10)
        assert np.linalg.norm(ring - lm[key], axis=1).min() < 1e-9
        assert lm[key][2] < j[f"shoulder_{side}"][2]  # below the shoulder joint
        near = np.linalg.norm(ring - j[f"shoulder_{side}"], axis=1) < 0.6 * 0.186 * h
        assert lm[key][2] <= ring[near, 2].min() + 1e-9  # the lowest of that boundary
    # perineum: on the lower torso between the legs, near both thighs
    tree = cKDTree(verts)
    to_thigh = [tree.query(lm["fp11"])[0]] + [
        np.linalg.norm(verts[labels == part] - lm["fp11"], axis=1).min() for part in (6, 8)
    ]
    assert to_thigh[0] < 1e-9 and max(to_thigh) < 0.05 * h, (pose, to_thigh)
    midline = abs((lm["fp11"] - j["pelvis"]) @ body.skeleton.rotations["pelvis"][:, 0])
    assert midline < 0.03 * h
    # waist and neck: centres of the cuts between parts 9/10 and 10/11
    for key, a, b in (("fp12", 9, 10), ("fp13", 10, 11)):
        ring = boundary_midpoints(verts, faces, labels, a, b)
        torso_only = ring[np.isin(label_points(body, ring), (a, b))]
        assert np.linalg.norm(torso_only.mean(axis=0) - lm[key]) < 0.03 * h, (pose, key)
    assert lm["fp11"][2] < lm["fp12"][2] < lm["fp13"][2] < j["head"][2]
