"""pcseg.parts: the part and landmark schema of SPEC.md, and the palette."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from pcseg.parts import (
    BACKGROUND,
    BODY_PART_IDS,
    LANDMARK_KEYS,
    LANDMARK_NAMES,
    PALETTE,
    PART_BOUNDING_LANDMARKS,
    PART_IDS,
    PART_NAMES,
    label_colors,
)

#: SPEC.md's part table: id -> (name, bounding landmarks)
SPEC_PARTS = {
    1: ("left_lower_arm", ("fp1", "fp2")),
    2: ("left_upper_arm", ("fp2", "fp3")),
    3: ("right_lower_arm", ("fp4", "fp5")),
    4: ("right_upper_arm", ("fp5", "fp6")),
    5: ("left_lower_leg", ("fp7", "fp8")),
    6: ("left_thigh", ("fp8", "fp11")),
    7: ("right_lower_leg", ("fp9", "fp10")),
    8: ("right_thigh", ("fp10", "fp11")),
    9: ("lower_torso", ("fp11", "fp12")),
    10: ("upper_torso", ("fp12", "fp13")),
    11: ("head", ("fp13",)),
}

SPEC_LANDMARKS = [
    "left_hand", "left_elbow", "left_underarm", "right_hand", "right_elbow", "right_underarm",
    "left_foot", "left_knee", "right_foot", "right_knee", "perineum", "waist_line", "neck",
]  # fmt: skip


def test_part_ids_and_names_follow_the_spec():
    assert BACKGROUND == 0 and PART_NAMES[0] == "background"
    assert sorted(PART_NAMES) == list(range(12))
    assert BODY_PART_IDS == tuple(range(1, 12))
    for pid, (name, bounds) in SPEC_PARTS.items():
        assert PART_NAMES[pid] == name
        assert PART_BOUNDING_LANDMARKS[pid] == bounds
    assert set(PART_BOUNDING_LANDMARKS) == set(BODY_PART_IDS)


def test_part_ids_invert_part_names():
    assert len(set(PART_NAMES.values())) == len(PART_NAMES)
    assert all(PART_NAMES[PART_IDS[name]] == name for name in PART_IDS)


def test_landmarks_follow_the_spec():
    assert LANDMARK_KEYS == tuple(f"fp{i}" for i in range(1, 14))
    assert [LANDMARK_NAMES[k] for k in LANDMARK_KEYS] == SPEC_LANDMARKS
    used = {k for bounds in PART_BOUNDING_LANDMARKS.values() for k in bounds}
    assert used == set(LANDMARK_KEYS)  # every landmark bounds some part


def test_palette_is_one_distinct_colour_per_label():
    assert PALETTE.shape == (12, 3) and PALETTE.dtype == np.uint8
    assert len(np.unique(PALETTE, axis=0)) == 12


def test_label_colors_of_known_ids():
    labels = np.array([0, 11, 3, 3, 1])
    colors = label_colors(labels)
    assert colors.shape == (5, 3) and colors.dtype == np.uint8
    np.testing.assert_array_equal(colors, PALETTE[labels])
    assert label_colors(np.array([], dtype=np.int64)).shape == (0, 3)


def test_label_colors_wrap_unknown_ids_onto_body_colours():
    """Cluster ids past 11 (and negatives) get a body colour, never background grey."""
    labels = np.array([12, 13, 22, 23, 100, -1, -11])
    colors = label_colors(labels)
    body = {tuple(c) for c in PALETTE[1:]}
    assert all(tuple(c) in body for c in colors)
    np.testing.assert_array_equal(colors[0], PALETTE[1])  # 12 wraps to the first body colour
    np.testing.assert_array_equal(colors[1], PALETTE[2])
    np.testing.assert_array_equal(colors[2], PALETTE[11])
    np.testing.assert_array_equal(colors[3], PALETTE[1])


@settings(max_examples=30, deadline=None)
@given(hnp.arrays(np.int64, st.integers(0, 50), elements=st.integers(-1000, 1000)), st.randoms())
def test_label_colors_permute_with_labels(labels, random):
    order = list(range(len(labels)))
    random.shuffle(order)
    np.testing.assert_array_equal(label_colors(labels)[order], label_colors(labels[order]))
    same = labels[:, None] == labels[None, :]
    colors = label_colors(labels)
    assert np.all((colors[:, None] == colors[None, :]).all(-1)[same])  # one colour per label
