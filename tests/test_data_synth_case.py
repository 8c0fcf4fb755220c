"""data_synth.case: whole synthetic cases - parts, sides, contacts, units, determinism, files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial import cKDTree

from data_synth import POSES, generate_case, write_case
from pcseg import io
from pcseg.errors import InputError
from pcseg.parts import BODY_PART_IDS, LANDMARK_KEYS


@pytest.fixture(scope="module")
def cases():
    """One case per posture; every third with floor and outliers, a few in mm / Y-up."""
    out = {}
    for i, pose in enumerate(POSES):
        out[pose] = generate_case(
            pose,
            100 + i,
            floor=(i % 3 == 0),
            outliers=(i % 3 == 0),
            units="mm" if i % 4 == 1 else "m",
            up="y" if i % 4 == 2 else "z",
        )
    return out


def _frame(case):
    up = np.asarray(case.meta["up_vector"])
    forward = np.asarray(case.meta["forward_vector"])
    return up, forward, np.cross(up, forward)


def _scale(case):
    return 1000.0 if case.meta["units"] == "mm" else 1.0


def test_posture_names_are_the_contract():
    assert POSES == (
        "t_pose",
        "a_pose",
        "arms_down",
        "hands_joined",
        "hands_on_hips",
        "walking",
        "arm_raised",
        "arms_crossed",
        "sitting",
        "squat",
        "arms_forward",
    )


@pytest.mark.parametrize("pose", POSES)
def test_every_posture_has_all_eleven_parts(cases, pose):
    case = cases[pose]
    counts = np.bincount(case.labels, minlength=12)
    assert case.labels.dtype == np.int64
    assert case.points.shape == (len(case.labels), 3)
    for part in BODY_PART_IDS:
        assert counts[part] >= 100, f"{pose}: part {part} has {counts[part]} points"
    assert set(np.unique(case.mesh_labels)) == set(BODY_PART_IDS)
    assert 25_000 <= case.meta["n_body_points"] <= 90_000


@pytest.mark.parametrize("pose", POSES)
def test_left_side_is_the_persons_left(cases, pose):
    case = cases[pose]
    up, forward, left = _frame(case)
    lm = case.landmarks
    # underarms, elbows and knees: the left one is on the person's left in every posture
    for l_key, r_key in (("fp3", "fp6"), ("fp8", "fp10")):
        assert (lm[l_key] - lm[r_key]) @ left > 0, (pose, l_key)
    if pose not in ("arms_crossed", "hands_joined"):
        assert (lm["fp1"] - lm["fp4"]) @ left > 0, pose
        assert (lm["fp2"] - lm["fp5"]) @ left > 0, pose
    # every left-part point lies on the left of the midline, on average
    centre = lm["fp12"]
    assert ((case.points[case.labels == 6] - centre) @ left).mean() > 0
    assert ((case.points[case.labels == 8] - centre) @ left).mean() < 0


@pytest.mark.parametrize("pose", ["t_pose", "walking", "sitting", "arm_raised"])
def test_face_and_feet_point_forward(cases, pose):
    case = cases[pose]
    up, forward, left = _frame(case)
    s = _scale(case)
    head = case.mesh_vertices[case.mesh_labels == 11]
    neck = case.landmarks["fp13"]
    level = (head - neck) @ up / (case.meta["stature_m"] * s)
    face_level = head[(level > 0.09) & (level < 0.11)]  # a slice through the nose
    offsets = face_level - face_level.mean(axis=0)
    offsets -= np.outer(offsets @ up, up)
    nose = offsets[np.argmax(np.linalg.norm(offsets, axis=1))]
    assert nose @ forward / np.linalg.norm(nose) > 0.8
    legs = [("fp7", "fp8"), ("fp9", "fp10")]
    if pose == "walking":  # the back leg's toes are behind its knee: check the front leg
        legs.sort(key=lambda fk: -(case.landmarks[fk[1]] @ forward))
        legs = legs[:1]
    for foot, knee in legs:
        assert (case.landmarks[foot] - case.landmarks[knee]) @ forward > 0.03 * s


def test_viewer_facing_the_person_sees_their_left_hand_on_the_right(cases):
    case = cases["t_pose"]
    up, forward, _ = _frame(case)
    viewer_forward = -forward  # a viewer in front looks back at the person
    viewer_right = np.cross(viewer_forward, up)
    assert (case.landmarks["fp1"] - case.landmarks["fp4"]) @ viewer_right > 1.2 * _scale(case)


def test_hands_touch_when_joined(cases):
    joined = cases["hands_joined"]
    s = _scale(joined)
    left = joined.mesh_vertices[joined.mesh_labels == 1]
    right = joined.mesh_vertices[joined.mesh_labels == 3]
    gap = cKDTree(right).query(left)[0].min()
    assert gap < 0.01 * s
    apart = cases["t_pose"]
    left = apart.mesh_vertices[apart.mesh_labels == 1]
    right = apart.mesh_vertices[apart.mesh_labels == 3]
    assert cKDTree(right).query(left)[0].min() > 0.8 * _scale(apart)


def test_floor_and_outliers_are_background(cases):
    case = cases["t_pose"]  # floor and outliers on
    up, _, _ = _frame(case)
    s = _scale(case)
    height = case.points @ up
    background = case.labels == 0
    assert case.meta["n_floor_points"] > 500 and case.meta["n_outliers"] > 0
    assert background.sum() == case.meta["n_floor_points"] + case.meta["n_outliers"]
    floor = background & (np.abs(height) < 0.01 * s)
    assert floor.sum() >= 0.95 * case.meta["n_floor_points"]
    assert height[~background].min() > -0.01 * s
    plain = cases["a_pose"]
    assert (plain.labels == 0).sum() == 0


def test_units_and_up_axis_transform_exactly():
    base = generate_case("walking", 7)
    other = generate_case("walking", 7, units="mm", up="y")
    rot = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    np.testing.assert_allclose(other.points, 1000.0 * base.points @ rot.T, atol=1e-6)
    np.testing.assert_array_equal(other.labels, base.labels)
    for key in LANDMARK_KEYS:
        np.testing.assert_allclose(
            other.landmarks[key], 1000.0 * rot @ base.landmarks[key], atol=1e-6
        )
    assert other.meta["up_vector"] == [0.0, 1.0, 0.0]
    assert base.meta["up_vector"] == [0.0, 0.0, 1.0]
    # the person's height runs along the up axis, in the stated units
    stature = base.meta["stature_m"]
    assert abs(np.ptp(base.mesh_vertices[:, 2]) - stature) < 0.04 * stature
    assert abs(np.ptp(other.mesh_vertices[:, 1]) - 1000.0 * stature) < 40.0 * stature


def test_facing_direction_varies_with_the_seed():
    facings = {generate_case("t_pose", s, n_points=5_000).meta["facing_deg"] for s in (1, 2)}
    assert len(facings) == 2


def test_same_seed_same_bytes(tmp_path):
    paths = []
    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
        case = generate_case("hands_joined", 3, floor=True, outliers=True)
        write_case(case, tmp_path / sub / "case.ply", mesh=True)
        paths.append(tmp_path / sub)
    names = sorted(p.name for p in paths[0].iterdir())
    assert names == ["case.landmarks.json", "case.mesh.ply", "case.ply", "case.truth.ply"]
    for name in names:
        assert (paths[0] / name).read_bytes() == (paths[1] / name).read_bytes(), name
    different = generate_case("hands_joined", 4, n_points=5_000)
    assert different.meta["stature_m"] != case.meta["stature_m"] or not np.array_equal(
        different.points[:10], case.points[:10]
    )


def test_write_case_files(cases, tmp_path):
    case = cases["arms_down"]
    entry = write_case(case, tmp_path / "person.ply")
    assert entry["input"] == "person.ply" and entry["truth"] == "person.truth.ply"
    assert entry["landmarks"] == "person.landmarks.json" and "mesh" not in entry
    for key in ("pose", "seed", "units", "up", "floor", "outliers", "stature_m", "shape"):
        assert entry[key] == case.meta[key]
    raw = io.read(tmp_path / "person.ply")
    assert raw.labels is None and raw.colors is None and raw.comments == []
    header = (tmp_path / "person.ply").read_bytes()[:400]
    assert b"label" not in header and b"comment" not in header
    np.testing.assert_array_equal(raw.points, case.points)
    truth = io.read(tmp_path / "person.truth.ply")
    np.testing.assert_array_equal(truth.points, case.points)
    np.testing.assert_array_equal(truth.labels, case.labels)
    assert truth.label_kind == "parts"
    marks = io.read_landmarks(tmp_path / "person.landmarks.json")
    assert set(marks) == set(LANDMARK_KEYS)
    np.testing.assert_allclose(marks["fp13"], case.landmarks["fp13"])
    meta = json.loads((tmp_path / "person.landmarks.json").read_text())["meta"]
    assert meta["pose"] == "arms_down" and meta["units"] == case.meta["units"]


def test_bad_arguments_are_input_errors():
    with pytest.raises(InputError, match="unknown pose"):
        generate_case("cartwheel", 1)
    with pytest.raises(InputError, match="units"):
        generate_case("t_pose", 1, units="cm")
    with pytest.raises(InputError, match="n_cameras"):
        generate_case("t_pose", 1, n_cameras=2)
    with pytest.raises(InputError, match="stature"):
        generate_case("t_pose", 1, shape={"stature_m": 2.5})
