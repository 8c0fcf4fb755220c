"""data_synth.labels: true parts follow the anatomy of SPEC.md."""

from __future__ import annotations

import numpy as np
import pytest

from data_synth.anthropometry import BodyShape
from data_synth.body import build_body
from data_synth.labels import label_points, segment_distance
from data_synth.landmarks import boundary_midpoints
from data_synth.poses import pose_spec
from data_synth.surface import extract_mesh
from pcseg.parts import PART_IDS


@pytest.fixture(scope="module")
def t_pose():
    body = build_body(BodyShape(stature_m=1.75), pose_spec("t_pose", np.random.default_rng(3)))
    verts, faces = extract_mesh(body)
    return body, verts, faces, label_points(body, verts)


def test_segment_distance():
    pts = np.array([[0.5, 1.0, 0.0], [-1.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    d, t = segment_distance(pts, np.zeros(3), np.array([2.0, 0.0, 0.0]))
    np.testing.assert_allclose(d, [1.0, 1.0, 1.0])
    np.testing.assert_allclose(t, [0.25, 0.0, 1.0])


def test_labels_are_body_parts_and_follow_point_order(t_pose):
    body, verts, _, labels = t_pose
    assert labels.dtype == np.int64 and set(np.unique(labels)) == set(range(1, 12))
    perm = np.random.default_rng(0).permutation(len(verts))[:3000]
    np.testing.assert_array_equal(label_points(body, verts[perm]), labels[perm])


def test_sides_in_the_canonical_frame(t_pose):
    _, verts, _, labels = t_pose
    for name in ("lower_arm", "upper_arm", "lower_leg", "thigh"):
        assert np.all(verts[labels == PART_IDS[f"left_{name}"], 0] < 0), name
        assert np.all(verts[labels == PART_IDS[f"right_{name}"], 0] > 0), name


def test_arm_parts_split_at_the_elbow_and_the_shoulder(t_pose):
    body, verts, faces, labels = t_pose
    j, h = body.skeleton.joints, body.shape.stature_m
    for side, lower, upper in (("left", 1, 2), ("right", 3, 4)):
        sh, el = j[f"shoulder_{side}"], j[f"elbow_{side}"]
        axis = (el - sh) / np.linalg.norm(el - sh)
        along_lower = (verts[labels == lower] - el) @ axis
        along_upper = (verts[labels == upper] - el) @ axis
        assert along_lower.min() > -0.015 * h  # forearm starts at the elbow
        assert along_upper.max() < 0.015 * h
        ring = boundary_midpoints(verts, faces, labels, lower, upper)
        assert np.abs((ring - el) @ axis).max() < 0.01 * h  # a cut through the elbow
        shoulder = boundary_midpoints(verts, faces, labels, upper, PART_IDS["upper_torso"])
        assert len(shoulder) > 20
        assert np.linalg.norm(shoulder - sh, axis=1).max() < 0.09 * h  # around the shoulder


def test_leg_and_torso_parts_split_at_knee_groin_and_waist(t_pose):
    body, verts, faces, labels = t_pose
    j, h = body.skeleton.joints, body.shape.stature_m
    for side, lower, thigh in (("left", 5, 6), ("right", 7, 8)):
        assert verts[labels == lower, 2].max() < j[f"knee_{side}"][2] + 0.015 * h
        assert verts[labels == thigh, 2].min() > j[f"knee_{side}"][2] - 0.015 * h
        groin = boundary_midpoints(verts, faces, labels, thigh, PART_IDS["lower_torso"])
        assert len(groin) > 20
        # the groin crease and gluteal fold run below the hip joint's height, near it
        assert groin[:, 2].max() < j[f"hip_{side}"][2] + 0.03 * h
        assert np.linalg.norm(groin - j[f"hip_{side}"], axis=1).max() < 0.15 * h
    waist = boundary_midpoints(
        verts, faces, labels, PART_IDS["lower_torso"], PART_IDS["upper_torso"]
    )
    assert np.abs(waist[:, 2] - body.natural_waist[2]).max() < 0.01 * h
    neck = boundary_midpoints(verts, faces, labels, PART_IDS["upper_torso"], PART_IDS["head"])
    assert np.abs(neck[:, 2] - j["neck_base"][2]).max() < 0.012 * h
    assert verts[labels == PART_IDS["head"], 2].min() > j["neck_base"][2] - 0.01 * h
