"""True part labels of surface points, from the skeleton and the body's segments.

A point first goes to the body region whose field is smallest there (torso,
head, one arm, one leg): in a concave blend that is the crease, so the
thigh/lower-torso boundary follows the groin crease and the gluteal fold and
the upper-arm/torso boundary runs from the armpit over the shoulder where the
deltoid meets the torso. Within a limb the nearest bone decides, so the
boundary passes through the elbow or knee; the torso splits at the plane
through its narrowest section (the natural waist); the head keeps the neck
above the plane at the base of the neck.
"""

from __future__ import annotations

import numpy as np

from pcseg.parts import PART_IDS

from .body import HAND_REACH, SEGMENTS, Body, waist_axis
from .skeleton import unit

__all__ = ["label_points", "segment_distance"]

_COL = {name: i for i, (name, _) in enumerate(SEGMENTS)}


def segment_distance(
    points: np.ndarray, a: np.ndarray, b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Distance of ``points`` (n, 3) to the segment ``a``-``b``; also the clamped parameter.

    Returns
    -------
    distance : (n,) float
    t : (n,) float
        Position of the nearest point along the segment, 0 at ``a``, 1 at ``b``.
    """
    ab = b - a
    t = np.clip(((points - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1), t


def _split_limb(points, root, joint, middle, end, normal):
    """True where a limb point belongs to the distal part (past the elbow/knee).

    The proximal bone runs root-joint, the distal one joint-middle-end (forearm
    and hand, shank and foot); the nearer bone wins, and where both are nearest
    at the joint itself the plane through the joint with ``normal`` decides.
    """
    d_prox, t_prox = segment_distance(points, root, joint)
    d_dist, t_dist = segment_distance(points, joint, middle)
    d_dist = np.minimum(d_dist, segment_distance(points, middle, end)[0])
    distal = d_dist < d_prox
    tie = (t_prox >= 1.0) & (t_dist <= 0.0)  # both nearest at the joint itself
    distal[tie] = ((points[tie] - joint) @ normal) > 0.0
    return distal


def label_points(body: Body, points: np.ndarray) -> np.ndarray:
    """Part id (1..11) of each point on or near the body surface.

    Parameters
    ----------
    body : Body
    points : (n, 3) float
        Canonical body frame, metres.

    Returns
    -------
    labels : (n,) int64
        Part ids of SPEC.md (never 0: every point is given to some part).
    """
    points = np.asarray(points, dtype=np.float64)
    sk = body.skeleton
    j, dirs = sk.joints, sk.dirs
    v = body.segment_sdfs(points)
    regions = np.column_stack(
        [
            v[:, _COL["torso"]],
            v[:, _COL["head"]],
            np.minimum(v[:, _COL["left_upper_arm"]], v[:, _COL["left_lower_arm"]]),
            np.minimum(v[:, _COL["right_upper_arm"]], v[:, _COL["right_lower_arm"]]),
            np.minimum(v[:, _COL["left_thigh"]], v[:, _COL["left_lower_leg"]]),
            np.minimum(v[:, _COL["right_thigh"]], v[:, _COL["right_lower_leg"]]),
        ]
    )
    region = np.argmin(regions, axis=1)
    labels = np.zeros(len(points), dtype=np.int64)

    # head and neck above the plane at the base of the neck
    h = sk.stature
    neck_axis = dirs["neck_up"]
    above = (points - j["neck_base"]) @ neck_axis > 0.0
    radial = np.linalg.norm(np.cross(points - j["neck_base"], neck_axis), axis=1)
    neck_r = 0.033 * h * body.shape.girth**0.5
    head = above & ((region == 1) | ((region == 0) & (radial < 1.3 * neck_r)))
    torso = ((region == 0) | (region == 1)) & ~head
    upper = (points - body.natural_waist) @ waist_axis(sk) > 0.0
    labels[head] = PART_IDS["head"]
    labels[torso & upper] = PART_IDS["upper_torso"]
    labels[torso & ~upper] = PART_IDS["lower_torso"]

    for side, col in (("left", 2), ("right", 3)):
        sel = np.flatnonzero(region == col)
        sh, el, wr = (j[f"{k}_{side}"] for k in ("shoulder", "elbow", "wrist"))
        tip = wr + dirs[f"hand_{side}"] * HAND_REACH * h
        normal = unit(unit(el - sh) + unit(wr - el))
        distal = _split_limb(points[sel], sh, el, wr, tip, normal)
        labels[sel] = np.where(distal, PART_IDS[f"{side}_lower_arm"], PART_IDS[f"{side}_upper_arm"])
    for side, col in (("left", 4), ("right", 5)):
        sel = np.flatnonzero(region == col)
        hip, kn, an = (j[f"{k}_{side}"] for k in ("hip", "knee", "ankle"))
        toe = an + dirs[f"foot_{side}"] * 0.12 * h
        normal = unit(unit(kn - hip) + unit(an - kn))
        distal = _split_limb(points[sel], hip, kn, an, toe, normal)
        labels[sel] = np.where(distal, PART_IDS[f"{side}_lower_leg"], PART_IDS[f"{side}_thigh"])
    return labels
