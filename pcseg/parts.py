"""The part schema of ``SPEC.md``: label ids, part names, landmarks, palette.

The label id of a part is its "level division order" in the paper's Table 2;
0 is "not body" (floor, outliers, other objects). Left and right are the
person's own anatomical sides.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "BACKGROUND",
    "PART_NAMES",
    "PART_IDS",
    "BODY_PART_IDS",
    "PART_BOUNDING_LANDMARKS",
    "LANDMARK_KEYS",
    "LANDMARK_NAMES",
    "PALETTE",
    "label_colors",
]

BACKGROUND = 0

#: label id -> part name, ids 0..11 (Table 2 order; 0 is background).
PART_NAMES: dict[int, str] = {
    0: "background",
    1: "left_lower_arm",
    2: "left_upper_arm",
    3: "right_lower_arm",
    4: "right_upper_arm",
    5: "left_lower_leg",
    6: "left_thigh",
    7: "right_lower_leg",
    8: "right_thigh",
    9: "lower_torso",
    10: "upper_torso",
    11: "head",
}

#: part name -> label id.
PART_IDS: dict[str, int] = {name: pid for pid, name in PART_NAMES.items()}

#: the eleven body parts, in peeling order.
BODY_PART_IDS: tuple[int, ...] = tuple(range(1, 12))

#: landmark key -> landmark name (the paper's Table 1).
LANDMARK_NAMES: dict[str, str] = {
    "fp1": "left_hand",
    "fp2": "left_elbow",
    "fp3": "left_underarm",
    "fp4": "right_hand",
    "fp5": "right_elbow",
    "fp6": "right_underarm",
    "fp7": "left_foot",
    "fp8": "left_knee",
    "fp9": "right_foot",
    "fp10": "right_knee",
    "fp11": "perineum",
    "fp12": "waist_line",
    "fp13": "neck",
}

#: landmark keys in Table 1 order (fp1 ... fp13).
LANDMARK_KEYS: tuple[str, ...] = tuple(LANDMARK_NAMES)

#: label id -> the landmarks that bound it (Table 2, last column).
PART_BOUNDING_LANDMARKS: dict[int, tuple[str, ...]] = {
    1: ("fp1", "fp2"),
    2: ("fp2", "fp3"),
    3: ("fp4", "fp5"),
    4: ("fp5", "fp6"),
    5: ("fp7", "fp8"),
    6: ("fp8", "fp11"),
    7: ("fp9", "fp10"),
    8: ("fp10", "fp11"),
    9: ("fp11", "fp12"),
    10: ("fp12", "fp13"),
    11: ("fp13",),
}

#: (12, 3) uint8 RGB colour of each label id; left parts warm, right parts cool,
#: so a left/right swap is visible at a glance. Background is a neutral grey.
PALETTE: np.ndarray = np.array(
    [
        [160, 160, 160],  # 0 background
        [230, 25, 75],  # 1 left_lower_arm    red
        [245, 130, 48],  # 2 left_upper_arm    orange
        [0, 130, 200],  # 3 right_lower_arm   blue
        [70, 240, 240],  # 4 right_upper_arm   cyan
        [145, 30, 180],  # 5 left_lower_leg    purple
        [240, 50, 230],  # 6 left_thigh        magenta
        [0, 128, 128],  # 7 right_lower_leg   teal
        [60, 180, 75],  # 8 right_thigh       green
        [255, 225, 25],  # 9 lower_torso       yellow
        [170, 110, 40],  # 10 upper_torso      brown
        [250, 190, 212],  # 11 head            pink
    ],
    dtype=np.uint8,
)


def label_colors(labels: np.ndarray) -> np.ndarray:
    """Colour each label with the part palette.

    Parameters
    ----------
    labels : (n,) int
        Label ids. Ids outside 0..11 (e.g. k-means clusters past 11) wrap
        around the palette's body colours.

    Returns
    -------
    colors : (n, 3) uint8
        RGB colour per label.
    """
    labels = np.asarray(labels, dtype=np.int64)
    index = np.where(
        (labels >= 0) & (labels < len(PALETTE)),
        labels,
        1 + np.mod(labels - 1, len(PALETTE) - 1),
    )
    return PALETTE[index]
