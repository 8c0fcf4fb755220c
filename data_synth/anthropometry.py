"""Body proportions as fractions of stature, and the random body-shape parameters.

Segment lengths and joint heights follow the classic table of segment lengths
as fractions of body height H (Drillis & Contini 1966, as drawn in Winter,
*Biomechanics and Motor Control of Human Movement*, Fig. 4.1): shoulder
0.818 H, elbow 0.630 H, wrist 0.485 H, hip 0.530 H, knee 0.285 H, ankle
0.039 H; upper arm 0.186 H, forearm 0.146 H, hand 0.108 H, thigh 0.245 H,
shank 0.246 H, foot length 0.152 H, foot width 0.055 H, shoulder width
0.259 H, hip width 0.191 H, head 0.130 H. Girths (as radii) follow adult
anthropometric survey means (ANSUR II), also as fractions of H.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from pcseg.errors import InputError

__all__ = ["BodyShape", "sample_shape", "shape_from", "PROPORTIONS"]

#: Segment lengths and landmark heights, fractions of stature.
PROPORTIONS: dict[str, float] = {
    "hip_height": 0.530,
    "knee_height": 0.285,
    "ankle_height": 0.039,
    "waist_height": 0.610,
    "chest_height": 0.720,
    "shoulder_height": 0.800,  # shoulder joint centre (acromion 0.818)
    "neck_base_height": 0.830,
    "upper_arm": 0.186,
    "forearm": 0.146,
    "hand": 0.108,
    "thigh": 0.245,
    "shank": 0.246,
    "foot_length": 0.152,
    "foot_width": 0.055,
    "shoulder_joint_half_width": 0.100,  # biacromial 0.259 H less the joint's inset
    "hip_joint_half_width": 0.048,
    "head_height": 0.130,
}


@dataclass(frozen=True)
class BodyShape:
    """Body-shape parameters of one synthetic person.

    Attributes
    ----------
    stature_m : float
        Standing height, metres (1.45 to 2.0).
    sex : str
        ``"female"`` or ``"male"``: sexed proportions (shoulders, hips, chest).
    girth : float
        Overall girth factor: 0.8 slim, 1.0 average, 1.45 heavy.
    shoulders : float
        Shoulder width factor, 0.9 (narrow) to 1.1 (wide).
    hips : float
        Hip width factor, 0.9 (narrow) to 1.1 (wide).
    """

    stature_m: float = 1.72
    sex: str = "male"
    girth: float = 1.0
    shoulders: float = 1.0
    hips: float = 1.0

    def as_dict(self) -> dict:
        """JSON-ready dict of the parameters."""
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in asdict(self).items()}

    @property
    def shoulder_factor(self) -> float:
        """Shoulder width relative to the table, sex included."""
        return self.shoulders * (1.03 if self.sex == "male" else 0.93)

    @property
    def hip_factor(self) -> float:
        """Hip width relative to the table, sex included."""
        return self.hips * (0.97 if self.sex == "male" else 1.07)


_RANGES = {
    "stature_m": (1.45, 2.0),
    "girth": (0.75, 1.5),
    "shoulders": (0.85, 1.15),
    "hips": (0.85, 1.15),
}


def shape_from(params: "BodyShape | dict | None", rng: np.random.Generator) -> BodyShape:
    """A body shape: random from ``rng``, with any given parameters overriding.

    The random draws are always made, so a given parameter never shifts the
    random stream of the rest of the case.

    Parameters
    ----------
    params : BodyShape, dict or None
        Parameters to fix (any subset of the :class:`BodyShape` fields).
    rng : numpy Generator
    """
    shape = sample_shape(rng)
    if params is None:
        return shape
    if isinstance(params, BodyShape):
        params = asdict(params)
    if not isinstance(params, dict):
        raise InputError(f"shape should be a BodyShape or a dict, is {type(params).__name__}")
    unknown = set(params) - set(asdict(shape))
    if unknown:
        raise InputError(f"unknown body-shape parameters: {', '.join(sorted(unknown))}")
    merged = {**asdict(shape), **params}
    if merged["sex"] not in ("female", "male"):
        raise InputError(f"sex should be 'female' or 'male', is {merged['sex']!r}")
    for key, (lo, hi) in _RANGES.items():
        value = float(merged[key])
        if not (lo - 1e-9 <= value <= hi + 1e-9):
            raise InputError(f"{key} should be within {lo}..{hi}, is {value}")
        merged[key] = value
    return BodyShape(**merged)


def sample_shape(rng: np.random.Generator) -> BodyShape:
    """Draw a random adult body shape.

    Stature depends on sex (female mean 1.63 m, male 1.76 m, sd 0.07 m,
    clipped to 1.45-2.0 m); girth is skewed towards heavier bodies, as in the
    population.
    """
    female = bool(rng.random() < 0.5)
    stature = float(np.clip(rng.normal(1.63 if female else 1.76, 0.075), 1.45, 2.0))
    girth = float(np.clip(0.78 + rng.gamma(2.2, 0.11), 0.75, 1.5))
    shoulders = float(np.clip(rng.normal(1.0, 0.05), 0.85, 1.15))
    hips = float(np.clip(rng.normal(1.0, 0.05), 0.85, 1.15))
    return BodyShape(
        stature_m=round(stature, 4),
        sex="female" if female else "male",
        girth=round(girth, 4),
        shoulders=round(shoulders, 4),
        hips=round(hips, 4),
    )
