"""The 13 true landmarks of SPEC.md, from the skeleton and the labelled body mesh.

- hand / foot (fp1, fp4, fp7, fp9): the mesh vertex of the lower arm (leg)
  farthest along the hand (foot) direction near the middle fingertip (the
  longest toe) - the extremity, on the surface;
- elbow / knee (fp2, fp5, fp8, fp10): the joint centre, inside the limb;
- underarm (fp3, fp6): the lowest point of the upper-arm/torso boundary near
  the shoulder (midpoints of mesh edges joining the two parts), on the surface;
- perineum (fp11): the lower-torso vertex between the legs farthest along the
  legs' mean direction (tilted towards the pelvis' down), on the surface;
- waist line (fp12): the centre of the torso's narrowest cross-section (the
  natural waist, :attr:`Body.natural_waist`), on the plane where part 9 meets
  part 10;
- neck (fp13): the centre of the neck's cross-section at its base, on the
  plane where part 10 meets part 11.
"""

from __future__ import annotations

import numpy as np

from pcseg.parts import PART_IDS

from .anthropometry import PROPORTIONS
from .body import HAND_REACH, Body
from .skeleton import unit

__all__ = ["compute_landmarks", "boundary_midpoints"]


def boundary_midpoints(
    vertices: np.ndarray, faces: np.ndarray, labels: np.ndarray, part_a: int, part_b: int
) -> np.ndarray:
    """Midpoints of the mesh edges that join a vertex of ``part_a`` to one of ``part_b``.

    Returns
    -------
    midpoints : (k, 3) float
    """
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    la, lb = labels[edges[:, 0]], labels[edges[:, 1]]
    cross = ((la == part_a) & (lb == part_b)) | ((la == part_b) & (lb == part_a))
    e = edges[cross]
    return 0.5 * (vertices[e[:, 0]] + vertices[e[:, 1]])


def _extremity(vertices, labels, part, near, direction, radius, fallback):
    sel = (labels == part) & (np.linalg.norm(vertices - near, axis=1) < radius)
    if not sel.any():
        return fallback
    cand = vertices[sel]
    return cand[np.argmax(cand @ direction)]


def compute_landmarks(
    body: Body, vertices: np.ndarray, faces: np.ndarray, labels: np.ndarray
) -> dict[str, np.ndarray]:
    """Landmarks fp1..fp13 of a posed body.

    Parameters
    ----------
    body : Body
    vertices : (v, 3) float
        Body mesh, canonical frame, metres.
    faces : (f, 3) int
    labels : (v,) int
        Part id per vertex (:func:`data_synth.labels.label_points`).

    Returns
    -------
    landmarks : dict of str to (3,) float
        ``fp1`` ... ``fp13``, canonical frame, metres.
    """
    sk = body.skeleton
    j, d = sk.joints, sk.dirs
    h = sk.stature
    out: dict[str, np.ndarray] = {}
    keys = {
        "left": ("fp1", "fp2", "fp3", "fp7", "fp8"),
        "right": ("fp4", "fp5", "fp6", "fp9", "fp10"),
    }
    for side, (k_hand, k_elbow, k_arm, k_foot, k_knee) in keys.items():
        tip = j[f"wrist_{side}"] + d[f"hand_{side}"] * HAND_REACH * h
        out[k_hand] = _extremity(
            vertices, labels, PART_IDS[f"{side}_lower_arm"], tip, d[f"hand_{side}"], 0.05 * h, tip
        )
        out[k_elbow] = j[f"elbow_{side}"].copy()
        shoulder = j[f"shoulder_{side}"]
        mids = boundary_midpoints(
            vertices, faces, labels, PART_IDS[f"{side}_upper_arm"], PART_IDS["upper_torso"]
        )
        mids = mids[np.linalg.norm(mids - shoulder, axis=1) < 0.6 * PROPORTIONS["upper_arm"] * h]
        if len(mids):
            out[k_arm] = mids[np.argmin(mids[:, 2])]
        else:  # no boundary found: the surface below the shoulder
            out[k_arm] = _nearest(vertices, shoulder - d["thorax_up"] * 0.05 * h)
        toe = j[f"ankle_{side}"] + d[f"foot_{side}"] * 0.12 * h
        out[k_foot] = _extremity(
            vertices, labels, PART_IDS[f"{side}_lower_leg"], toe, d[f"foot_{side}"], 0.06 * h, toe
        )
        out[k_knee] = j[f"knee_{side}"].copy()
    thighs = unit(unit(j["knee_left"] - j["hip_left"]) + unit(j["knee_right"] - j["hip_right"]))
    down = unit(thighs - d["pelvis_up"])
    lateral = sk.rotations["pelvis"][:, 0]
    half = 0.5 * np.linalg.norm(j["hip_left"] - j["hip_right"])
    between = (labels == PART_IDS["lower_torso"]) & (
        np.abs((vertices - j["pelvis"]) @ lateral) < 0.25 * half
    )
    if between.any():
        cand = vertices[between]
        out["fp11"] = cand[np.argmax(cand @ down)]
    else:
        out["fp11"] = _nearest(vertices, j["pelvis"] + down * 0.06 * h)
    out["fp12"] = body.natural_waist.copy()
    out["fp13"] = j["neck_base"].copy()
    return {f"fp{i}": np.asarray(out[f"fp{i}"], dtype=np.float64) for i in range(1, 14)}


def _nearest(vertices: np.ndarray, point: np.ndarray) -> np.ndarray:
    return vertices[np.argmin(np.linalg.norm(vertices - point, axis=1))].copy()
