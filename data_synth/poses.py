"""The postures, as joint angles and limb directions, each with small random jitter.

Everything here is in the canonical body frame: metres, ``+z`` up, the person
facing ``+y``. Limb vectors are written *side-local*, ``(lateral, forward,
up)``, with ``lateral`` pointing away from the body's midline on that limb's
side, so one spec serves both sides (see :func:`to_body`). IK targets are in
fractions of stature, relative to the waist joint, in the thorax frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from pcseg.errors import InputError

__all__ = ["POSES", "ArmSpec", "LegSpec", "PoseSpec", "pose_spec", "SIDE_SIGN", "to_body"]

POSES: tuple[str, ...] = (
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

#: x sign of each side's lateral direction. Facing +y with +z up, the person's
#: own left is up x forward = z x y = -x; their right is +x.
SIDE_SIGN: dict[str, float] = {"left": -1.0, "right": 1.0}


def to_body(vec: np.ndarray, side: str) -> np.ndarray:
    """Side-local ``(lateral, forward, up)`` to body-frame ``(x, y, z)``."""
    v = np.asarray(vec, dtype=np.float64)
    return np.array([SIDE_SIGN[side] * v[0], v[1], v[2]])


@dataclass(frozen=True)
class ArmSpec:
    """How one arm is placed.

    Either by directions (``upper``, ``fore``: side-local unit vectors of the
    upper arm and forearm in the thorax frame) or by inverse kinematics
    (``target``: the wrist, fractions of stature from the waist joint,
    side-local; ``pole``: where the elbow points). ``contact`` moves the IK
    target along ``contact_dir`` until the palm (or, with ``contact_at="wrist"``,
    the wrist) rests on the torso (``"torso"``), or the palm reaches the midline,
    against the other hand (``"midline"``).
    """

    upper: tuple = (0.0, 0.0, -1.0)
    fore: tuple = (0.0, 0.0, -1.0)
    hand: tuple | None = None  # hand direction; None: continue the forearm
    palm: tuple = (-1.0, 0.0, 0.0)  # palm normal hint (faces medially by default)
    target: tuple | None = None
    pole: tuple = (1.0, -0.5, -0.3)
    contact: str | None = None
    contact_dir: tuple = (1.0, 0.0, 0.0)
    contact_gap: float = 0.0  # extra offset from the contact surface, fraction of stature
    contact_at: str = "palm"  # what rests on the torso: "palm" or "wrist"


@dataclass(frozen=True)
class LegSpec:
    """How one leg is placed (angles in degrees, body frame).

    ``flex``: hip flexion, the thigh swung forward from hanging straight down;
    ``abduct``: thigh swung outwards; ``knee``: knee flexion; ``foot_pitch``:
    toes raised (+) or lowered (-); ``toe_out``: foot turned outwards.
    """

    flex: float = 0.0
    abduct: float = 3.0
    knee: float = 0.0
    foot_pitch: float = 0.0
    toe_out: float = 8.0


@dataclass(frozen=True)
class PoseSpec:
    """A whole posture: trunk leans (degrees, + is forward), head pitch (+ looks down), limbs."""

    name: str
    pelvis_lean: float = 0.0
    thorax_lean: float = 0.0
    head_pitch: float = 0.0
    arms: dict = field(default_factory=dict)
    legs: dict = field(default_factory=dict)


def _both(spec) -> dict:
    return {"left": spec, "right": spec}


_DOWN_ARM = ArmSpec(upper=(0.12, 0.02, -0.99), fore=(0.08, 0.12, -0.99))


def _base_specs() -> dict[str, PoseSpec]:
    stand = _both(LegSpec())
    return {
        "t_pose": PoseSpec(
            "t_pose",
            arms=_both(ArmSpec(upper=(1, 0, 0), fore=(1, 0.02, 0), palm=(0, 0, -1))),
            legs=_both(LegSpec(abduct=5.0)),
        ),
        "a_pose": PoseSpec(
            "a_pose",
            arms=_both(
                ArmSpec(upper=(0.78, 0.0, -0.62), fore=(0.74, 0.05, -0.67), palm=(0, 0, -1))
            ),
            legs=_both(LegSpec(abduct=7.0)),
        ),
        "arms_down": PoseSpec("arms_down", arms=_both(_DOWN_ARM), legs=stand),
        "hands_joined": PoseSpec(
            "hands_joined",
            arms=_both(
                ArmSpec(
                    target=(0.03, 0.085, -0.005),
                    hand=(0.0, 0.4, -0.92),
                    palm=(-1, 0, 0),
                    pole=(1.0, -0.6, -0.4),
                    contact="midline",
                    contact_dir=(1.0, 0.0, 0.0),
                )
            ),
            legs=stand,
        ),
        "hands_on_hips": PoseSpec(
            "hands_on_hips",
            arms=_both(
                ArmSpec(
                    target=(0.06, -0.01, 0.005),
                    hand=(-0.2, 0.72, -0.66),
                    palm=(-1, 0, 0),
                    pole=(1.0, -0.4, 0.0),
                    contact="torso",
                    contact_dir=(1.0, 0.0, 0.0),
                )
            ),
            legs=_both(LegSpec(abduct=6.0)),
        ),
        "walking": PoseSpec(
            "walking",
            thorax_lean=3.0,
            arms={
                "left": ArmSpec(upper=(0.12, -0.34, -0.93), fore=(0.1, -0.1, -0.99)),
                "right": ArmSpec(upper=(0.12, 0.36, -0.92), fore=(0.08, 0.62, -0.78)),
            },
            legs={
                "left": LegSpec(flex=22.0, abduct=2.0, knee=6.0, foot_pitch=14.0),
                "right": LegSpec(flex=-14.0, abduct=2.0, knee=22.0, foot_pitch=-18.0),
            },
        ),
        "arm_raised": PoseSpec(
            "arm_raised",
            arms={
                "left": ArmSpec(upper=(0.32, 0.08, 0.94), fore=(0.22, 0.1, 0.97)),
                "right": _DOWN_ARM,
            },
            legs=stand,
        ),
        "arms_crossed": PoseSpec(
            "arms_crossed",
            arms={
                "left": ArmSpec(
                    target=(-0.075, 0.0, 0.085),
                    hand=(-0.7, -0.35, 0.2),
                    palm=(0, -1, 0),
                    pole=(1.0, 0.25, -0.6),
                    contact="torso",
                    contact_dir=(0.0, 1.0, 0.0),
                    contact_gap=0.04,
                    contact_at="wrist",
                ),
                "right": ArmSpec(
                    target=(-0.075, 0.0, 0.055),
                    hand=(-0.7, -0.35, 0.25),
                    palm=(0, -1, 0),
                    pole=(1.0, 0.25, -0.6),
                    contact="torso",
                    contact_dir=(0.0, 1.0, 0.0),
                    contact_gap=0.014,
                    contact_at="wrist",
                ),
            },
            legs=stand,
        ),
        "sitting": PoseSpec(
            "sitting",
            pelvis_lean=-6.0,
            thorax_lean=8.0,
            arms=_both(
                ArmSpec(upper=(0.15, 0.35, -0.92), fore=(0.06, 0.93, -0.36), palm=(0, 0, -1))
            ),
            legs=_both(LegSpec(flex=90.0, abduct=7.0, knee=90.0, toe_out=10.0)),
        ),
        "squat": PoseSpec(
            "squat",
            pelvis_lean=35.0,
            thorax_lean=8.0,
            head_pitch=-35.0,
            # thorax-frame directions: with the trunk leaning ~43 deg the arms reach forward level
            arms=_both(ArmSpec(upper=(0.15, 0.8, 0.58), fore=(0.1, 0.75, 0.66), palm=(0, 0, -1))),
            legs=_both(LegSpec(flex=98.0, abduct=16.0, knee=128.0, toe_out=18.0)),
        ),
        "arms_forward": PoseSpec(
            "arms_forward",
            arms=_both(ArmSpec(upper=(0.1, 1.0, 0.02), fore=(0.05, 1.0, 0.0), palm=(0, 0, -1))),
            legs=stand,
        ),
    }


_SPECS = _base_specs()


def _jitter_vec(vec, rng: np.random.Generator, deg: float) -> tuple:
    v = np.asarray(vec, dtype=np.float64)
    v = v / np.linalg.norm(v)
    v = v + rng.normal(0.0, np.radians(deg), 3)
    return tuple(float(x) for x in v / np.linalg.norm(v))


def _jitter_arm(arm: ArmSpec, rng: np.random.Generator) -> ArmSpec:
    target = arm.target
    if target is not None:
        target = tuple(float(t) for t in np.asarray(target) + rng.normal(0.0, 0.006, 3))
    return replace(
        arm,
        upper=_jitter_vec(arm.upper, rng, 4.0),
        fore=_jitter_vec(arm.fore, rng, 5.0),
        hand=None if arm.hand is None else _jitter_vec(arm.hand, rng, 5.0),
        target=target,
    )


def _jitter_leg(leg: LegSpec, rng: np.random.Generator) -> LegSpec:
    j = rng.normal(0.0, 1.0, 5)
    return LegSpec(
        flex=leg.flex + 3.0 * j[0],
        abduct=max(0.5, leg.abduct + 1.5 * j[1]),
        knee=max(0.0, leg.knee + 3.0 * j[2]),
        foot_pitch=leg.foot_pitch + 2.0 * j[3],
        toe_out=leg.toe_out + 3.0 * j[4],
    )


def pose_spec(name: str, rng: np.random.Generator) -> PoseSpec:
    """The posture ``name`` with random jitter on every angle and target.

    Parameters
    ----------
    name : str
        One of :data:`POSES`.
    rng : numpy Generator

    Returns
    -------
    spec : PoseSpec
        For ``arm_raised`` the raised side is drawn at random too.
    """
    if name not in _SPECS:
        raise InputError(f"unknown pose {name!r}; choose one of {', '.join(POSES)}")
    spec = _SPECS[name]
    arms = dict(spec.arms)
    if name == "arm_raised" and rng.random() < 0.5:
        arms = {"left": arms["right"], "right": arms["left"]}
    j = rng.normal(0.0, 1.0, 3)
    return PoseSpec(
        name=name,
        pelvis_lean=spec.pelvis_lean + 2.0 * j[0],
        thorax_lean=spec.thorax_lean + 2.0 * j[1],
        head_pitch=spec.head_pitch + 4.0 * j[2],
        arms={side: _jitter_arm(arms[side], rng) for side in ("left", "right")},
        legs={side: _jitter_leg(spec.legs[side], rng) for side in ("left", "right")},
    )
