"""Forward and inverse kinematics of the articulated skeleton.

The canonical body frame: metres, ``+z`` up, the person facing ``+y``, their
own left towards ``-x`` (up x forward = z x y = -x), the floor at ``z = 0``
once :func:`drop_to_floor` has run. Joint positions are in that frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .anthropometry import PROPORTIONS, BodyShape
from .poses import ArmSpec, LegSpec, PoseSpec, to_body

__all__ = ["Skeleton", "lean", "build_trunk", "place_arm", "two_bone_ik", "unit"]

SIDES = ("left", "right")


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` scaled to length 1."""
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 1e-12 else v


def lean(deg: float) -> np.ndarray:
    """Rotation about ``x`` that tips ``+z`` towards ``+y`` by ``deg`` degrees; (3, 3)."""
    t = np.radians(deg)
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def _perp(v: np.ndarray, axis: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Unit component of ``v`` perpendicular to the unit ``axis``."""
    p = v - (v @ axis) * axis
    if np.linalg.norm(p) < 1e-6:
        p = fallback - (fallback @ axis) * axis
    return unit(p)


@dataclass
class Skeleton:
    """Joint positions and limb frames of one posed body.

    Attributes
    ----------
    stature : float
        Metres.
    joints : dict of str to (3,) float
        ``pelvis`` (hip-joint midpoint), ``waist``, ``chest``, ``neck_base``,
        ``head``; per side ``hip_*``, ``knee_*``, ``ankle_*``, ``shoulder_*``,
        ``elbow_*``, ``wrist_*``.
    dirs : dict of str to (3,) float
        Unit vectors: ``pelvis_up``, ``thorax_up``, ``neck_up``, ``forward``
        (thorax), ``head_forward``; per side ``foot_*``, ``hand_*`` (finger
        direction), ``palm_*`` (palm normal), ``thumb_*`` (thumb side).
    rotations : dict of str to (3, 3) float
        ``pelvis``, ``thorax``, ``head`` frames.
    """

    stature: float
    joints: dict = field(default_factory=dict)
    dirs: dict = field(default_factory=dict)
    rotations: dict = field(default_factory=dict)

    def translate(self, offset: np.ndarray) -> None:
        """Move every joint by ``offset`` (3,)."""
        for key in self.joints:
            self.joints[key] = self.joints[key] + offset


def build_trunk(shape: BodyShape, pose: PoseSpec) -> Skeleton:
    """Pelvis, spine, head and legs of the posed skeleton (arms come later).

    Returns
    -------
    skeleton : Skeleton
        With the pelvis at the table's hip height; the floor is not yet fixed.
    """
    h = shape.stature_m
    p = PROPORTIONS
    sk = Skeleton(stature=h)
    r_pelvis = lean(pose.pelvis_lean)
    r_thorax = r_pelvis @ lean(pose.thorax_lean)
    r_head = r_thorax @ lean(pose.head_pitch)
    sk.rotations.update(pelvis=r_pelvis, thorax=r_thorax, head=r_head)
    pelvis = np.array([0.0, 0.0, p["hip_height"] * h])
    waist = pelvis + r_pelvis @ np.array([0.0, -0.004, p["waist_height"] - p["hip_height"]]) * h
    rise = lambda z, y=0.0: waist + r_thorax @ np.array([0.0, y, z - p["waist_height"]]) * h  # noqa: E731
    sk.joints.update(
        pelvis=pelvis,
        waist=waist,
        chest=rise(p["chest_height"]),
        neck_base=rise(p["neck_base_height"], -0.008),
    )
    sk.joints["head"] = sk.joints["neck_base"] + r_head @ np.array([0.0, 0.008, 0.104]) * h
    sk.dirs.update(
        pelvis_up=r_pelvis[:, 2],
        thorax_up=r_thorax[:, 2],
        forward=r_thorax[:, 1],
        neck_up=r_head[:, 2],
        head_forward=r_head[:, 1],
    )
    for side in SIDES:
        lateral = to_body((1.0, 0.0, 0.0), side)
        hip = pelvis + r_pelvis @ (lateral * p["hip_joint_half_width"] * shape.hip_factor * h)
        sk.joints[f"shoulder_{side}"] = waist + r_thorax @ (
            lateral * p["shoulder_joint_half_width"] * shape.shoulder_factor * h
            + np.array([0.0, -0.012, p["shoulder_height"] - p["waist_height"]]) * h
        )
        _place_leg(sk, side, hip, pose.legs[side], h)
    return sk


def _place_leg(sk: Skeleton, side: str, hip: np.ndarray, leg: LegSpec, h: float) -> None:
    p = PROPORTIONS
    a, f = np.radians(leg.abduct), np.radians(leg.flex)
    shank_pitch = np.radians(leg.flex - leg.knee)
    thigh = to_body((np.sin(a), np.sin(f) * np.cos(a), -np.cos(f) * np.cos(a)), side)
    shank = to_body((np.sin(a) * 0.5, np.sin(shank_pitch), -np.cos(shank_pitch)), side)
    knee = hip + unit(thigh) * p["thigh"] * h
    ankle = knee + unit(shank) * p["shank"] * h
    to, fp = np.radians(leg.toe_out), np.radians(leg.foot_pitch)
    foot = to_body((np.sin(to) * np.cos(fp), np.cos(to) * np.cos(fp), np.sin(fp)), side)
    sk.joints.update({f"hip_{side}": hip, f"knee_{side}": knee, f"ankle_{side}": ankle})
    sk.dirs[f"foot_{side}"] = unit(foot)


def two_bone_ik(
    root: np.ndarray, target: np.ndarray, l1: float, l2: float, pole: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Elbow (or knee) and end positions reaching from ``root`` towards ``target``.

    Parameters
    ----------
    root, target : (3,) float
    l1, l2 : float
        Bone lengths.
    pole : (3,) float
        Direction the middle joint bends towards.

    Returns
    -------
    middle, end : (3,) float
        ``end`` is ``target``, pulled in if it was out of reach.
    """
    span = target - root
    dist = float(np.linalg.norm(span))
    e = unit(span)
    dist = float(np.clip(dist, abs(l1 - l2) + 1e-4, l1 + l2 - 1e-4))
    along = (l1 * l1 - l2 * l2 + dist * dist) / (2.0 * dist)
    height = np.sqrt(max(l1 * l1 - along * along, 0.0))
    bend = _perp(unit(pole), e, np.array([0.0, 0.0, -1.0]))
    return root + along * e + height * bend, root + dist * e


def place_arm(
    sk: Skeleton,
    side: str,
    arm: ArmSpec,
    wrist_target: np.ndarray | None = None,
) -> None:
    """Set the elbow, wrist and hand frame of one arm.

    Parameters
    ----------
    sk : Skeleton
        With the trunk built.
    side : {"left", "right"}
    arm : ArmSpec
    wrist_target : (3,) float, optional
        Body-frame wrist position for IK (already resolved against contacts);
        None: place the arm by the spec's directions.
    """
    h = sk.stature
    p = PROPORTIONS
    r_t = sk.rotations["thorax"]
    shoulder = sk.joints[f"shoulder_{side}"]
    l1, l2 = p["upper_arm"] * h, p["forearm"] * h
    if wrist_target is None:
        upper = unit(r_t @ to_body(arm.upper, side))
        fore = unit(r_t @ to_body(arm.fore, side))
        elbow = shoulder + upper * l1
        wrist = elbow + fore * l2
    else:
        elbow, wrist = two_bone_ik(shoulder, wrist_target, l1, l2, r_t @ to_body(arm.pole, side))
        fore = unit(wrist - elbow)
    hand = fore if arm.hand is None else unit(r_t @ to_body(arm.hand, side))
    palm = _perp(r_t @ to_body(arm.palm, side), hand, r_t @ to_body((0.0, 0.0, -1.0), side))
    # thumb side: right hand t = hand x palm, left hand the mirror (palm x hand)
    thumb = np.cross(hand, palm) if side == "right" else np.cross(palm, hand)
    sk.joints.update({f"elbow_{side}": elbow, f"wrist_{side}": wrist})
    sk.dirs.update({f"hand_{side}": hand, f"palm_{side}": palm, f"thumb_{side}": unit(thumb)})
