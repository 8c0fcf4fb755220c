"""The body as a smooth union of tapered capsules and ellipsoids around the skeleton.

Each body *segment* (torso, head, and the upper and lower part of every limb)
is a smooth union of a few primitives; the segments are joined with wider
blends, so armpits, crotch and neck are concave fillets rather than
intersecting shapes. Hands have a palm, four fingers and a thumb, feet a heel
and a forefoot pointing forward, the head a jaw and a nose on its front.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .anthropometry import PROPORTIONS, BodyShape
from .poses import PoseSpec, to_body
from .sdf import Ellipsoid, Primitive, RoundCone, smooth_min
from .skeleton import SIDES, Skeleton, build_trunk, place_arm, unit

__all__ = ["Body", "Segment", "build_body", "waist_axis", "SEGMENTS"]

#: segment names in the order they are joined, with their blend widths
#: (fraction of stature) towards the body built so far.
SEGMENTS: tuple[tuple[str, float], ...] = (
    ("torso", 0.0),
    ("head", 0.03),
    ("left_thigh", 0.035),
    ("right_thigh", 0.035),
    ("left_lower_leg", 0.014),
    ("right_lower_leg", 0.014),
    ("left_upper_arm", 0.024),
    ("right_upper_arm", 0.024),
    ("left_lower_arm", 0.012),
    ("right_lower_arm", 0.012),
)

#: the segment each segment is blended with (its anatomical parent).
PARENT_SEGMENT: dict[str, str] = {
    "head": "torso",
    "left_thigh": "torso",
    "right_thigh": "torso",
    "left_lower_leg": "left_thigh",
    "right_lower_leg": "right_thigh",
    "left_upper_arm": "torso",
    "right_upper_arm": "torso",
    "left_lower_arm": "left_upper_arm",
    "right_lower_arm": "right_upper_arm",
}

#: how far past a primitive's box its field is evaluated; farther away the
#: field is clamped to this value (a lower bound on the true distance).
_FAR = 0.12


@dataclass
class Segment:
    """A body segment: primitives with the blend width each joins with (metres)."""

    name: str
    primitives: list = field(default_factory=list)

    def add(self, prim: Primitive, k: float) -> None:
        self.primitives.append((prim, float(k)))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        boxes = [p.bounds() for p, _ in self.primitives]
        return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)

    def sdf(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of ``points`` (n, 3) to the segment; (n,) float, clamped at ``_FAR``."""
        out = np.full(len(points), _FAR)
        sel = _in_box(points.T, *self.bounds())
        if len(sel) == 0:
            return out
        sub = points[sel]
        columns = np.ascontiguousarray(sub.T)
        vals = np.full(len(sub), _FAR)
        for prim, k in self.primitives:
            idx = _in_box(columns, *prim.bounds())
            if len(idx) == 0:
                continue
            full = len(idx) == len(sub)
            d = np.minimum(prim.sdf(sub if full else sub[idx]), _FAR)
            if full:
                vals = smooth_min(vals, d, k)
            else:
                vals[idx] = smooth_min(vals[idx], d, k)
        out[sel] = vals
        return out


def _in_box(columns: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Indices of the points (given as (3, n) coordinate rows) within ``_FAR`` of a box."""
    lo = lo - _FAR
    hi = hi + _FAR
    x, y, z = columns
    mask = (x > lo[0]) & (x < hi[0])
    mask &= (y > lo[1]) & (y < hi[1])
    mask &= (z > lo[2]) & (z < hi[2])
    return np.flatnonzero(mask)


@dataclass
class Body:
    """A posed body: its skeleton, shape and segments.

    Attributes
    ----------
    skeleton : Skeleton
    shape : BodyShape
    segments : dict of str to Segment
    joins : dict of str to float
        Blend width of each segment towards the rest, metres.
    """

    skeleton: Skeleton
    shape: BodyShape
    segments: dict
    joins: dict

    def segment_sdfs(self, points: np.ndarray) -> np.ndarray:
        """Per-segment signed distances; (n, len(SEGMENTS)) float, columns in SEGMENTS order."""
        points = np.asarray(points, dtype=np.float64)
        return np.column_stack([self.segments[name].sdf(points) for name, _ in SEGMENTS])

    def sdf(self, points: np.ndarray, segment_values: np.ndarray | None = None) -> np.ndarray:
        """Signed distance to the whole body surface; (n,) float.

        Each segment is blended only with its anatomical parent (a fillet at
        the elbow, shoulder, hip, knee, neck); segments that merely touch (a
        hand on the thigh, hands held, thighs together) meet in a plain union,
        a sharp crease as skin against skin, not a welded web.
        """
        values = self.segment_sdfs(points) if segment_values is None else segment_values
        column = {name: col for col, (name, _) in enumerate(SEGMENTS)}
        out = values[:, 0]
        for col, (name, _) in enumerate(SEGMENTS[1:], start=1):
            parent = values[:, column[PARENT_SEGMENT[name]]]
            out = np.minimum(out, smooth_min(parent, values[:, col], self.joins[name]))
        return out

    @cached_property
    def natural_waist(self) -> np.ndarray:
        """Centre of the torso's narrowest cross-section: SPEC's waist line point, (3,) float.

        SPEC puts the waist line at the narrowest girth between the top of the
        pelvis and the lowest rib. Sections of the torso segment alone (no arm
        pressed to it) normal to the waist axis are sampled from 3% of stature
        below the waist joint to 7% above it; the torso narrows into a broad
        plateau there, so the waist is the middle of the sections within 2% of
        the smallest area, not the noisy minimum itself.
        """
        sk = self.skeleton
        h = sk.stature
        axis = waist_axis(sk)
        u = unit(np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0]))
        v = np.cross(axis, u)
        cell = 0.004 * h
        grid = np.arange(-0.2 * h, 0.2 * h, cell)
        gu, gv = (g.ravel() for g in np.meshgrid(grid, grid))
        plane = gu[:, None] * u + gv[:, None] * v
        offsets = np.arange(-0.03, 0.0701, 0.005) * h
        areas, centres = [], []
        for offset in offsets:
            points = sk.joints["waist"] + offset * axis + plane
            inside = self.segments["torso"].sdf(points) < 0.0
            areas.append(int(inside.sum()))
            centres.append(points[inside].mean(axis=0) if inside.any() else points.mean(axis=0))
        areas = np.asarray(areas)
        narrow = np.flatnonzero(areas <= 1.02 * areas.min())
        middle = narrow[np.argmin(np.abs(offsets[narrow] - offsets[narrow].mean()))]
        return np.asarray(centres[middle], dtype=np.float64)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box ``(lo, hi)`` around every primitive, each (3,) float."""
        boxes = [seg.bounds() for seg in self.segments.values()]
        return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)


def waist_axis(sk: Skeleton) -> np.ndarray:
    """Normal of the waist plane (between the pelvis' and the thorax's up), (3,) float."""
    return unit(sk.dirs["pelvis_up"] + sk.dirs["thorax_up"])


def _frame(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Rotation whose columns are unit ``x``, ``y`` made orthogonal to it, and ``x`` cross ``y``."""
    x = unit(x)
    y = unit(y - (y @ x) * x)
    return np.column_stack([x, y, np.cross(x, y)])


def _torso(sk: Skeleton, shape: BodyShape) -> Segment:
    h = sk.stature
    g, hf, sf = shape.girth, shape.hip_factor, shape.shoulder_factor
    female = shape.sex == "female"
    r_p, r_t = sk.rotations["pelvis"], sk.rotations["thorax"]
    pel, waist = sk.joints["pelvis"], sk.joints["waist"]
    seg = Segment("torso")
    at_p = lambda v: pel + r_p @ (np.asarray(v) * h)  # noqa: E731
    at_t = lambda v: waist + r_t @ (np.asarray(v) * h)  # noqa: E731
    gw = g**0.8
    seg.add(
        Ellipsoid(at_p([0, -0.006, 0.015]), r_p, np.array([0.093 * hf * gw, 0.056 * g, 0.07]) * h),
        0,
    )
    for s in (-1.0, 1.0):  # buttocks
        seg.add(
            Ellipsoid(
                at_p([s * 0.042 * hf * gw, -0.03 * g, -0.008]),
                r_p,
                np.array([0.046 * hf * gw, 0.044 * g, 0.056]) * h,
            ),
            0.03 * h,
        )
    waist_w = (0.066 if female else 0.072) * gw
    seg.add(Ellipsoid(waist, r_t, np.array([waist_w, 0.05 * g, 0.075]) * h), 0.05 * h)
    if g > 1.0:  # belly
        seg.add(
            Ellipsoid(
                at_t([0, 0.012 + 0.02 * (g - 1.0), -0.01]),
                r_t,
                np.array([0.058 * g, 0.045 * g, 0.065]) * h,
            ),
            0.04 * h,
        )
    chest_w = 0.086 * sf * g**0.6
    seg.add(
        Ellipsoid(at_t([0, -0.004, 0.115]), r_t, np.array([chest_w, 0.058 * g**0.9, 0.095]) * h),
        0.05 * h,
    )
    sh_l, sh_r = sk.joints["shoulder_left"], sk.joints["shoulder_right"]
    up = sk.dirs["thorax_up"]
    inset = 0.012 * h
    seg.add(
        RoundCone(
            sh_l + (sh_r - sh_l) * inset / np.linalg.norm(sh_r - sh_l) - up * 0.012 * h,
            sh_r - (sh_r - sh_l) * inset / np.linalg.norm(sh_r - sh_l) - up * 0.012 * h,
            0.034 * h * g**0.5,
            0.034 * h * g**0.5,
        ),
        0.04 * h,
    )
    if female:
        for s in (-1.0, 1.0):
            seg.add(
                Ellipsoid(
                    at_t([s * 0.043 * sf, 0.046 * g**0.9, 0.1]),
                    r_t,
                    np.array([0.036, 0.03, 0.033]) * h * g**0.5,
                ),
                0.02 * h,
            )
    return seg


def _head(sk: Skeleton, shape: BodyShape) -> Segment:
    h = sk.stature
    r_h = sk.rotations["head"]
    head, neck = sk.joints["head"], sk.joints["neck_base"]
    seg = Segment("head")
    at = lambda v: head + r_h @ (np.asarray(v) * h)  # noqa: E731
    neck_r = 0.033 * h * shape.girth**0.5
    seg.add(
        RoundCone(
            neck - sk.dirs["neck_up"] * 0.01 * h, at([0, -0.012, -0.03]), neck_r, neck_r * 0.95
        ),
        0,
    )
    seg.add(Ellipsoid(at([0, 0, 0]), r_h, np.array([0.044, 0.054, 0.064]) * h), 0.02 * h)
    seg.add(Ellipsoid(at([0, 0.022, -0.036]), r_h, np.array([0.034, 0.038, 0.03]) * h), 0.015 * h)
    nose = _frame(r_h[:, 2], r_h[:, 1])
    seg.add(
        Ellipsoid(at([0, 0.053, -0.008]), nose, np.array([0.017, 0.0115, 0.011]) * h), 0.004 * h
    )
    for s in (-1.0, 1.0):  # ears
        seg.add(
            Ellipsoid(at([s * 0.044, -0.004, -0.004]), r_h, np.array([0.006, 0.012, 0.02]) * h),
            0.004 * h,
        )
    return seg


def _leg(sk: Skeleton, shape: BodyShape, side: str) -> tuple[Segment, Segment]:
    h = sk.stature
    g = shape.girth
    hip, knee, ankle = (sk.joints[f"{j}_{side}"] for j in ("hip", "knee", "ankle"))
    foot = sk.dirs[f"foot_{side}"]
    thigh = Segment(f"{side}_thigh")
    top = hip + unit(knee - hip) * 0.02 * h  # the thigh's top sphere stays inside the hip
    thigh.add(RoundCone(top, knee, 0.05 * h * g**0.9, 0.033 * h * g**0.6), 0)
    lower = Segment(f"{side}_lower_leg")
    shank = unit(ankle - knee)
    lower.add(RoundCone(knee, ankle, 0.032 * h * g**0.6, 0.02 * h * g**0.4), 0)
    # calf muscle: behind the upper shank
    back = unit(np.cross(np.cross(shank, -foot), shank))
    calf = _frame(shank, back)
    lower.add(
        Ellipsoid(
            knee + shank * 0.085 * h - back * 0.006 * h,
            calf,
            np.array([0.075, 0.03 * g**0.7, 0.028 * g**0.7]) * h,
        ),
        0.02 * h,
    )
    f_up = unit(np.array([0.0, 0.0, 1.0]) - foot[2] * foot)
    fl = PROPORTIONS["foot_length"]
    lower.add(
        RoundCone(
            ankle - foot * 0.017 * h - f_up * 0.02 * h,
            ankle + foot * 0.02 * h - f_up * 0.02 * h,
            0.018 * h,
            0.019 * h,
        ),
        0.012 * h,
    )
    fore = _frame(foot, np.cross(f_up, foot))
    lower.add(
        Ellipsoid(
            ankle + foot * (fl * 0.42) * h - f_up * 0.025 * h,
            fore,
            np.array([fl * 0.36, 0.027 * g**0.3, 0.014]) * h,
        ),
        0.02 * h,
    )
    return thigh, lower


def _hand(seg: Segment, sk: Skeleton, side: str) -> None:
    h = sk.stature
    wrist = sk.joints[f"wrist_{side}"]
    d, n, t = (sk.dirs[f"{k}_{side}"] for k in ("hand", "palm", "thumb"))
    rot = np.column_stack([d, t, n])
    seg.add(
        Ellipsoid(
            wrist + d * 0.03 * h - t * 0.004 * h,
            rot,
            np.array([0.035, 0.024, HAND_HALF_THICKNESS]) * h,
        ),
        0.01 * h,
    )
    # index, middle (on the hand's axis, the longest), ring, little finger
    for offset, length in zip(
        (0.0115, 0.0, -0.011, -0.021), (0.043, FINGER_LENGTH, 0.045, 0.036), strict=True
    ):
        base = wrist + d * 0.058 * h + t * offset * h
        seg.add(
            RoundCone(
                base,
                base + unit(d + t * offset * 0.6) * (length - 0.0042) * h,
                0.0052 * h,
                0.0042 * h,
            ),
            0.004 * h,
        )
    base = wrist + d * 0.012 * h + t * 0.018 * h
    seg.add(
        RoundCone(
            base, base + unit(d * 0.8 + t * 0.55 + n * 0.15) * 0.042 * h, 0.0065 * h, 0.005 * h
        ),
        0.008 * h,
    )


#: half thickness of the palm and the middle finger's length, fractions of stature.
HAND_HALF_THICKNESS = 0.0095
FINGER_LENGTH = 0.048
#: wrist to the middle fingertip, fraction of stature.
HAND_REACH = 0.058 + FINGER_LENGTH


def _arm(sk: Skeleton, shape: BodyShape, side: str) -> tuple[Segment, Segment]:
    h = sk.stature
    g = shape.girth
    sh, el, wr = (sk.joints[f"{j}_{side}"] for j in ("shoulder", "elbow", "wrist"))
    upper = Segment(f"{side}_upper_arm")
    upper.add(RoundCone(sh, el, 0.028 * h * g**0.8, 0.02 * h * g**0.6), 0)
    upper.add(
        Ellipsoid(
            sh + unit(el - sh) * 0.02 * h,
            _frame(unit(el - sh), sk.dirs["forward"]),
            np.array([0.05, 0.031 * g**0.7, 0.031 * g**0.7]) * h,
        ),
        0.015 * h,
    )
    lower = Segment(f"{side}_lower_arm")
    lower.add(RoundCone(el, wr, 0.021 * h * g**0.6, 0.0135 * h * g**0.4), 0)
    _hand(lower, sk, side)
    return upper, lower


def _resolve_target(sk: Skeleton, side: str, spec, torso: Segment) -> np.ndarray:
    """Body-frame wrist target of an IK arm, moved along its contact direction."""
    h = sk.stature
    r_t = sk.rotations["thorax"]
    target = sk.joints["waist"] + r_t @ to_body(spec.target, side) * h
    if spec.contact is None:
        return target
    direction = unit(r_t @ to_body(spec.contact_dir, side))
    hand = unit(r_t @ to_body(spec.hand, side)) if spec.hand is not None else None
    palm_offset = hand * 0.03 * h if hand is not None else np.zeros(3)
    if spec.contact == "midline":
        lateral = r_t @ to_body((1.0, 0.0, 0.0), side)
        want = 0.75 * HAND_HALF_THICKNESS * h
        now = (target + palm_offset - sk.joints["waist"]) @ lateral
        return target + direction * (want - now) / max(direction @ lateral, 1e-3)
    # "torso": slide the palm (or wrist) until it rests on the torso's surface
    probe = palm_offset if spec.contact_at == "palm" else np.zeros(3)
    gap = (HAND_HALF_THICKNESS + spec.contact_gap) * h
    lo, hi = 0.0, 0.4 * h
    f = lambda t: float(torso.sdf((target + probe + direction * t)[None])[0]) - gap  # noqa: E731
    if f(lo) > 0:
        return target
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return target + direction * hi


def build_body(shape: BodyShape, pose: PoseSpec) -> Body:
    """Pose the skeleton and wrap it in a surface, feet on the floor ``z = 0``.

    Parameters
    ----------
    shape : BodyShape
    pose : PoseSpec

    Returns
    -------
    body : Body
    """
    sk = build_trunk(shape, pose)
    torso = _torso(sk, shape)
    for side in SIDES:
        spec = pose.arms[side]
        target = None if spec.target is None else _resolve_target(sk, side, spec, torso)
        place_arm(sk, side, spec, target)
    segments = {"torso": torso, "head": _head(sk, shape)}
    for side in SIDES:
        segments[f"{side}_thigh"], segments[f"{side}_lower_leg"] = _leg(sk, shape, side)
        segments[f"{side}_upper_arm"], segments[f"{side}_lower_arm"] = _arm(sk, shape, side)
    joins = {name: k * shape.stature_m for name, k in SEGMENTS}
    body = Body(skeleton=sk, shape=shape, segments=segments, joins=joins)
    return body
