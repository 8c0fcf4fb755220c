"""The method of the paper, end to end: HKS feature points -> 13 landmarks -> peeling.

:class:`Segmenter` has the scikit-learn face that the k-means baseline has
(parameters in ``__init__``, work in ``fit``, results in ``labels_``), so the
CLI and :mod:`pcseg.evaluation` treat both alike. All geometry runs on the
working subsample in canonical metres (+z up, :mod:`pcseg.prepare`); labels
and landmarks are carried back to every input point and to input coordinates.
"""

from __future__ import annotations

import dataclasses
import logging
import time

import numpy as np
from scipy.spatial import cKDTree

from .errors import InputError
from .features import DEFAULT_TARGET_POINTS, detect_features
from .frame import perpendicular_unit, up_rotation
from .geodesic import DistanceMemo, geodesic_distances, geodesic_graph, largest_components
from .landmarks import (
    FOREARM_SHARE,
    HAND_REFINE_LIMIT,
    MIN_BRANCH_BANDS,
    MIN_ROOT_DISTANCE,
    TORSO_SHARE,
    arm_branches,
    arm_hangs,
    arm_joint,
    bent_elbow,
    bent_tip,
    choose_body_tips,
    distal_axis_point,
    elbow_at_reach,
    elbow_on_branch,
    facing_direction,
    forearm_side,
    hanging_underarm,
    head_over_feet,
    held_hand_elbow,
    higher_underarm,
    inner_shell_excess,
    kneecap_knee,
    limb_profile,
    mirror_misplaced_underarms,
    neck_centre,
    on_inner_shell,
    perineum_node,
    refine_tips,
    ring_underarm,
    underside_underarm,
    usual_underarms,
    waist_centre,
)
from .parts import BACKGROUND, LANDMARK_KEYS
from .peel import (
    MIN_UNDERARM_OFFSET,
    THIGH_TOP_REACH,
    THIGH_TUBE,
    anchor_ring,
    claim_beyond_armholes,
    claim_off_the_shell,
    claim_resting_forearms,
    cut_armhole,
    cut_thigh_top,
    detour,
    fill_unlabelled,
    keep_to_tube,
    merge_stray_pieces,
    peel_parts,
    share_by_own_tube,
    split_head,
    split_held_hands,
    split_limb_at_joint,
    split_torso_by_sections,
    thigh_top_plane,
)

__all__ = ["Segmenter", "segment"]

log = logging.getLogger(__name__)

#: share of the foot-to-crotch geodesic distance before which no leg root is sought
LEG_ROOT_REACH = 0.8
#: share of the foot-to-head geodesic distance before which no leg root is
#: sought: free legs meet the torso at 0.48-0.57 of it on dev44 (the torso's
#: first points at 0.50-0.57), thighs pressed together spread the rings at
#: 0.41-0.47 (geodesic lengths hold in every posture; contacts between the
#: thighs do not shorten the way from the foot to the head); nor is the
#: crotch (the true one lies at 0.48-0.59 of it, standing, on 8888; where
#: thighs pressed together put it 9-14 cm low, at 0.41-0.45)
LEG_HEAD_SHARE = 0.46
#: toes-to-knee share of the toes-to-crown geodesic distance, for a straight
#: leg: 0.327 (median 0.3266, mean 0.3276, sd 0.0067) over 160 straight
#: standing legs of two development sets (seeds 101, 17171; the ring centre
#: nearest the true knee), re-measured in session 17 (0.329 in session 14,
#: with the tips found then), where Drillis & Contini's foot-to-ankle 0.12
#: plus shank 0.246 of stature over the measured toes-to-crown 1.13 statures
#: give 0.324. Nearer than the share of the toes-to-root distance (mean
#: error 0.0073 of stature against 0.0095): the root moves with the
#: contacts round the thighs, the crown does not.
KNEE_HEAD_SHARE = 0.327
#: limb radii between a hand's root-ring centre and its underarm beyond which
#: the hand's rings spilled at a contact (a free arm's root is beside it)
SPILLED_ROOT_OFFSET = 3.0
#: the nearer foot's geodesic distance from the head is at least this share
#: of the farther's (0.88-1.0 on 241 of 242 development cases; 0.70 where a
#: buttock stood in for a foot that HKS missed)
FOOT_SYMMETRY = 0.8
#: metres of detour allowed inside a spilled arm's lower and upper part
#: between their landmarks (``peel.detour``): the forearm's own surface
#: lies on near-shortest paths from the fingertip to the elbow, a thigh
#: under the resting hand does not; the deltoid bulges past the underarm.
SPILLED_DETOUR = {"lower": 0.06, "upper": 0.15}
#: a thigh's top is cut at its oblique plane (``peel.thigh_top_plane``)
#: while the thigh bends from the torso's axis by less than this: 1-32
#: degrees standing and walking, 65-90 sitting and squatting on the
#: development cases, where the foot's rings already reach the fold
THIGH_TOP_MAX_FLEXION = np.radians(45.0)
#: a thigh bent from the torso's axis by this much or more lies folded up
#: beside the belly and is left out of the waist's girths: 110-122 degrees
#: squatting, 48-92 sitting on the development cases (dev44)
WAIST_FOLDED_THIGH = np.radians(100.0)
#: share of the perineum-to-neck length that a spilled arm's elbow lies out
#: from the torso's midplane, at least, on its own side (the underarms'
#: ``MIN_UNDERARM_OFFSET``): elbows lie out at the body's sides
MIN_ELBOW_OFFSET = 0.15
#: metres between the user's two hands below which they are held together
#: (the true tips of held hands lie 2-4 cm apart; free hands far more)
USER_HELD_GAP = 0.1
#: crossed arms hold both hands before the chest, over the other arm: above
#: this share of the height from the perineum to the neck (0.57-0.78 on 770
#: development scans, true landmarks). Hands on the hips, at 0.16-0.30,
#: spill their rings over the hips, past the midline on heavy bodies, and
#: their forearms seem to run across.
CROSSED_HANDS_RISE = 0.45
#: metres from the other hand's tip within which the head's arm branch
#: holds no elbow: crossed arms' hand grasps the other upper arm, and the
#: branch down that arm turns onto the hand
OTHER_HAND_CLEARANCE = 0.1

#: points this near the torso's innermost shell (share of the perineum-to-neck
#: length, about 1 cm) are its own surface, which the arms' peeling does not
#: take (``_torso_shell_excess``; the armholes still give the shoulder to the arm)
TORSO_SURFACE_MARGIN = 0.02
#: what lies farther than this off the torso's innermost shell (share of
#: the perineum-to-neck length, about 2 cm: half the head's beside-arm
#: ``SHELL_MARGIN``) stands off the torso, and next to a lower arm is that
#: lower arm (``claim_resting_forearms``, within ``RESTING_FOREARM_REACH``
#: metres, more than a hand's length)
OFF_TORSO_MARGIN = 0.04
RESTING_FOREARM_REACH = 0.15
#: an upper arm within 20 degrees of level (this sine) and within about 37
#: degrees of the person's left-right axis (this cosine) is held out to the
#: side, and its armhole is cut through the root ring's underarm
#: (``_held_out_sideways``)
SIDEWAYS_LEVEL = float(np.sin(np.radians(20.0)))
SIDEWAYS_SHARE = 0.8

UP = np.array([0.0, 0.0, 1.0])

#: a guessed up axis is doubted, and another axis tried, when the head
#: stands over the feet at a lower cosine than this (``head_over_feet``:
#: 0.90-1.0 under the true axis on 440 development cases, 0.48 and 0.64
#: for the two squats whose longest extent was not their height)
UPRIGHT = 0.85

#: metres within which a candidate on a piece cut off the main component
#: (a toe's tip parted by creases) moves to the nearest node of it
ISLAND_REACH = 0.05

#: below this median landmark confidence the result is flagged as doubtful.
LOW_CONFIDENCE = 0.2

#: landmarks that lie on the surface (the others are joint or section centres).
SURFACE_LANDMARKS = ("fp1", "fp3", "fp4", "fp6", "fp7", "fp9", "fp11")
#: the tips: (left key, right key) per limb kind.
TIPS = {"arm": ("fp1", "fp4"), "leg": ("fp7", "fp9")}
JOINTS = {"arm": ("fp2", "fp5"), "leg": ("fp8", "fp10")}


class Segmenter:
    """Segment a human scan into the 11 parts of Table 2 with 13 landmarks.

    Parameters
    ----------
    units : str or float, optional
        Input units (``"m"``, ``"cm"``, ``"mm"`` or metres per unit); guessed when None.
    up : str, optional
        Input up axis (``"x"``, ``"y"``, ``"z"``, optionally ``"-"``-prefixed); guessed when
        None: from the floor, else the longest extent, unless the head then does not stand
        over the feet (``UPRIGHT``) and does under another axis.
    landmarks : dict of str to (3,) float, optional
        User landmarks in input coordinates overriding the automatic ones
        (any subset of ``fp1`` ... ``fp13``), as the paper's user interaction.
    k, l : int
        DHKS neighbours and points kept per diffusion time (paper: 5 and 50).
    target_points : int
        Size of the working subsample.
    torso_cut : {"sections", "geodesic"}
        How parts 9-11 are cut once the limbs are peeled: the planes through
        the waist and neck sections (default; on a fresh 60-case dataset
        accuracy 0.746 against 0.712, better in 10 of 11 postures), or the
        paper's equation 14 (geodesic balls from the perineum and the top of
        the head).

    Attributes
    ----------
    labels_ : (n,) int64
        Part id per input point (0 for background).
    landmarks_ : dict of str to (3,) float
        The 13 landmarks, input coordinates.
    confidence_ : dict of str to float
        Per-landmark confidence in [0, 1] (1 for user landmarks).
    candidates_ : (c, 3) float
        HKS feature points, input coordinates.
    diagnostics_ : dict
        Timings, choices and fallbacks.
    """

    label_kind = "parts"
    name = "segment"

    def __init__(
        self,
        units=None,
        up=None,
        landmarks=None,
        k: int = 5,
        l: int = 50,  # noqa: E741 - the paper's name
        target_points: int = DEFAULT_TARGET_POINTS,
        torso_cut: str = "sections",
    ):
        if torso_cut not in ("geodesic", "sections"):
            raise InputError(f"torso_cut should be 'geodesic' or 'sections', is {torso_cut!r}")
        self.torso_cut = torso_cut
        self.units = units
        self.up = up
        self.landmarks = landmarks
        self.k = k
        self.l = l
        self.target_points = target_points

    def fit(self, points: np.ndarray, faces: np.ndarray | None = None) -> "Segmenter":
        """Segment ``points`` (n, 3) (with ``faces`` (m, 3) for a mesh)."""
        start = time.perf_counter()
        feats = detect_features(
            points,
            faces,
            units=self.units,
            up=self.up,
            k=self.k,
            l=self.l,
            target_points=self.target_points,
        )
        prepared = feats.prepared
        t_features = time.perf_counter()
        graph = geodesic_graph(prepared.working_points)
        component = largest_components(graph, min_share=0.0)
        alive = component == 0
        persistence = [len(t) / len(feats.times) for t in feats.candidate_times]
        distances = DistanceMemo(graph)
        if prepared.diagnostics.get("up_guessed") == "longest_axis":
            upright = _upright_axis(
                prepared, graph, alive, feats.candidates, persistence, distances
            )
            if upright != prepared.up_axis:
                log.warning(
                    "the head stands over the feet better with %s up than with %s; taking %s",
                    upright,
                    prepared.up_axis,
                    upright,
                )
                prepared = prepared.reoriented(upright, points)
                prepared.diagnostics["up_guessed"] = "head_over_feet"
                feats = dataclasses.replace(feats, prepared=prepared)
        work = prepared.working_points
        diagnostics: dict = {
            "features": feats.diagnostics,
            "working_points": len(work),
            "main_component_share": float(alive.mean()),
        }
        override = {}
        if self.landmarks:
            unknown = set(self.landmarks) - set(LANDMARK_KEYS)
            if unknown:
                raise InputError(f"unknown landmark keys: {', '.join(sorted(unknown))}")
            override = {
                key: prepared.to_canonical(np.asarray(xyz, float)[None])[0]
                for key, xyz in self.landmarks.items()
            }
        result = _locate_and_peel(
            work,
            graph,
            alive,
            feats.candidates,
            persistence,
            override,
            diagnostics,
            self.torso_cut,
            distances,
        )
        labels_w, canonical, confidence = result
        labels = np.full(prepared.n_input, BACKGROUND, dtype=np.int64)
        body = prepared.body_mask
        labels[body] = labels_w[prepared.input_to_working[body]]
        self.labels_ = labels
        self.landmarks_ = {key: prepared.to_input(canonical[key][None])[0] for key in LANDMARK_KEYS}
        self.confidence_ = confidence
        self.candidates_ = prepared.to_input(work[feats.candidates])
        diagnostics["timings"] = {
            "features_s": t_features - start,
            "segment_s": time.perf_counter() - t_features,
            "total_s": time.perf_counter() - start,
        }
        diagnostics["warnings"] = []
        median_confidence = float(np.median(list(confidence.values())))
        if median_confidence < LOW_CONFIDENCE:
            message = (
                f"low landmark confidence (median {median_confidence:.2f}): the landmarks and "
                "parts are probably wrong (is this a person? touching limbs?); look at the "
                "report, or give the landmarks yourself with --landmarks"
            )
            log.warning("%s", message)
            diagnostics["warnings"].append(message)
        self.prepared_ = prepared
        self.features_ = feats
        self.diagnostics_ = diagnostics
        return self


def segment(points: np.ndarray, faces: np.ndarray | None = None, **params) -> Segmenter:
    """One call: ``Segmenter(**params).fit(points, faces)``."""
    return Segmenter(**params).fit(points, faces)


# --------------------------------------------------------------------------- the method


def _locate_and_peel(
    work,
    graph,
    alive,
    candidates,
    persistence,
    override,
    diagnostics,
    torso_cut="sections",
    distances=None,
):
    """Landmarks and labels on the working points; returns (labels (w,), landmarks, confidence).

    ``distances``, a ``DistanceMemo`` of ``graph``, holds those already
    computed for the tips' choice.
    """
    tree = cKDTree(work)
    nearest = lambda xyz: int(tree.query(xyz)[1])  # noqa: E731
    confidence: dict[str, float] = {}
    memo = DistanceMemo(graph) if distances is None else distances
    roles, tips, tip_d, role_conf = _choose_tips(
        work, graph, alive, candidates, persistence, diagnostics, distances=memo
    )
    # a hand's tip stays on the hand (a farther "extremity" is its forearm,
    # when the hand rests on the body)
    move_limit = np.full(len(tips), np.inf)
    move_limit[list(roles["hands"])] = HAND_REFINE_LIMIT
    tips, tip_d = refine_tips(graph, tips, tip_d, max_move=move_limit)
    head_top = int(tips[roles["head"]])
    # user tips replace the automatic tip nearest to them
    limbs: dict[str, list[int]] = {
        "arm": [int(tips[i]) for i in roles["hands"]],
        "leg": [int(tips[i]) for i in roles["feet"]],
    }
    fixed_sides: dict[str, dict[int, str]] = {"arm": {}, "leg": {}}
    for kind, (left_key, right_key) in TIPS.items():
        given = [key for key in (left_key, right_key) if key in override]
        # hands held together: one tip for both, named and matched to their
        # elbows as found (the user's points are kept as landmarks)
        held = len(given) == 2 and kind == "arm" and _held_by_user(*(override[k] for k in given))
        for key in given[:1] if held else given:
            node = nearest(override[key])
            slot = int(np.argmin([np.linalg.norm(work[t] - work[node]) for t in limbs[kind]]))
            limbs[kind][slot] = node
            if not held:
                fixed_sides[kind][slot] = key
    # the refined tips' distances are at hand; only user tips need their own
    distances = {int(t): d for t, d in zip(tips, tip_d, strict=True)}
    for node in (n for kind in limbs for n in limbs[kind] if n not in distances):
        distances[node] = geodesic_distances(graph, node)
    # no leg root short of its share of the way to the head: thighs pressed
    # together spill a foot's rings onto the other thigh, which spread early
    leg_floor = {t: _leg_root_floor(distances[t][head_top]) for t in limbs["leg"]}
    knee_at = {t: _straight_knee_distance(distances[t][head_top]) for t in limbs["leg"]}
    profiles = {
        "arm": [limb_profile(work, distances[t], t, "arm") for t in limbs["arm"]],
        "leg": [
            limb_profile(work, distances[t], t, "leg", leg_floor[t], knee_at[t])
            for t in limbs["leg"]
        ],
    }
    front, front_conf = facing_direction(work, profiles["leg"], UP)
    left = np.cross(UP, front)
    diagnostics["front"] = front.tolist()
    positions: dict[str, np.ndarray] = {}
    named: dict[str, object] = {}
    for kind, (left_key, right_key) in TIPS.items():
        pair = profiles[kind]
        # legs by their knees: the root rings of thighs pressed together
        # wrap both thighs, and their centres lie near the midline
        side = [float((p.joint if kind == "leg" else p.root_centre) @ left) for p in pair]
        left_slot = int(np.argmax(side))
        if fixed_sides[kind]:
            slot, key = next(iter(fixed_sides[kind].items()))
            left_slot = slot if key == left_key else 1 - slot
        margin = abs(side[0] - side[1])
        for slot, key in ((left_slot, left_key), (1 - left_slot, right_key)):
            named[key] = pair[slot]
            positions[key] = work[pair[slot].tip]
            confidence[key] = float(
                role_conf * min(1.0, front_conf + 0.5) * min(1.0, margin / 0.15)
            )
    for tip_key, joint_key in zip(TIPS["leg"], JOINTS["leg"], strict=True):
        prof = named[tip_key]
        positions[joint_key] = prof.joint
        confidence[joint_key] = confidence[tip_key] * (1.0 if prof.joint_from_bend else 0.7)
    legs = named["fp7"], named["fp9"]
    # (no nearer a foot than its leg's root floor: thighs pressed together
    # join below the crotch, and the feet's wavefronts meet there first)
    per = perineum_node(
        work,
        distances[legs[0].tip],
        distances[legs[1].tip],
        legs[0].root_distance,
        legs[1].root_distance,
        UP,
        hips=(legs[0].root_centre, legs[1].root_centre),
        d_head=distances[head_top],
        floors=(leg_floor[legs[0].tip], leg_floor[legs[1].tip]),
    )
    positions["fp11"] = work[per]
    confidence["fp11"] = min(confidence["fp7"], confidence["fp9"])
    # a leg's root is no nearer its foot than the crotch: rings fanning out
    # round a bent knee look like the torso's, so search again past them
    crotch = nearest(override["fp11"]) if "fp11" in override else per
    for tip_key, joint_key in (("fp7", "fp8"), ("fp9", "fp10")):
        prof = named[tip_key]
        reach = LEG_ROOT_REACH * float(distances[prof.tip][crotch])
        # (a profile already searched from its floor would come out the same)
        if prof.root_distance < reach and reach > leg_floor[prof.tip]:
            named[tip_key] = prof = limb_profile(
                work, distances[prof.tip], prof.tip, "leg", reach, knee_at[prof.tip]
            )
            positions[joint_key] = prof.joint
    # a bent knee's kneecap is an HKS candidate; the rings of a leg folded
    # calf on thigh spill at the contact and miss the knee
    pool, _ = _live_candidates(work, candidates, persistence, alive)
    spare = pool[~np.isin(pool, tips)]
    for tip_key, other_key, joint_key in (("fp7", "fp9", "fp8"), ("fp9", "fp7", "fp10")):
        prof = named[tip_key]
        knee = kneecap_knee(
            work,
            prof,
            distances[prof.tip],
            distances[named[other_key].tip],
            float(distances[prof.tip][crotch]),
            spare,
            UP,
        )
        if knee is not None:
            positions[joint_key] = knee
    d_head = distances[head_top]
    neck, neck_ring, neck_conf = neck_centre(work, d_head)
    positions["fp13"] = neck
    confidence["fp13"] = role_conf * neck_conf
    rooted = {"fp1": named["fp1"], "fp4": named["fp4"]}
    shoulder_mid = 0.5 * (rooted["fp1"].root_centre + rooted["fp4"].root_centre)
    for tip_key, key in (("fp1", "fp3"), ("fp4", "fp6")):
        prof = rooted[tip_key]
        ring = prof.root_ring if len(prof.root_ring) else np.array([prof.tip])
        positions[key] = work[ring_underarm(work, tree, ring, shoulder_mid, UP)]
        confidence[key] = confidence[tip_key] * float(np.clip((prof.root_jump - 1.0), 0.0, 1.0))
    positions.update({k: v for k, v in override.items() if k != "fp12"})
    for key in override:
        confidence[key] = 1.0

    # the head's wavefront sees the arms apart from the torso: its rings of
    # the torso beside an arm are no arm, whatever the hand's rings say
    branch, beside = np.zeros(len(work), dtype=np.int64), np.zeros(len(work), dtype=bool)
    armpits, arm_axes = {}, {}
    if len(neck_ring):
        branch, beside, armpits, arm_axes = arm_branches(
            work, graph, d_head, positions["fp13"], float(np.median(d_head[neck_ring])), left, UP
        )
        beside = _kept_beside(work, beside, positions, [distances[t] for t in limbs["leg"]], crotch)
    # the side of the arm named left, against the other arm's root (one
    # root alone can sit across the midline: a hand on the opposite thigh)
    named_left = 1 if (rooted["fp1"].root_centre - rooted["fp4"].root_centre) @ left >= 0 else -1
    # the underarms: the limb roots' or where the arm branches start, and
    # one from rings that spilled onto a knee or across the chest takes its
    # partner's place, mirrored
    root_underarms = {key: positions[key] for key in ("fp3", "fp6")}
    placed, misplaced = _place_underarms(
        root_underarms, positions, work, armpits, named_left, left, override
    )
    positions.update(placed)
    # crossed arms and held hands, which the roots name wrong
    forearm = FOREARM_SHARE * float(np.linalg.norm(positions["fp13"] - positions["fp11"]))
    forearm /= TORSO_SHARE
    hand_nodes = {key: named[key].tip for key in TIPS["arm"]}
    crossed, held_elbows = False, {}
    user_underarm = bool({"fp3", "fp6"} & set(override))
    if not fixed_sides["arm"]:
        crossed, hand_nodes, held_elbows = _arms_named_by_forearms(
            work,
            graph,
            named,
            positions,
            distances,
            d_head,
            forearm,
            left,
            not (misplaced and user_underarm),
            override,
        )
    # a branch lost at the shoulders (the half of a band split there that
    # is not the torso's) leaves its arm no armpit: the branches are sought
    # again past it, for the underarms alone (restarted low, a branch can
    # start at a hand hanging beside the thigh, no arm's axis; its torso
    # rings, taken too, cost a user's true perineum more than they gave:
    # notes/segment.md, sessions 27 to 30); not for crossed arms or held
    # hands, whose forearms before the chest it finds. Without a branch
    # lost that short the search would come out the same, and is not run.
    lost_short = any(0 < len(axis) < MIN_BRANCH_BANDS for axis in arm_axes.values())
    if lost_short and not (crossed or held_elbows):
        armpits = arm_branches(
            work,
            graph,
            d_head,
            positions["fp13"],
            float(np.median(d_head[neck_ring])),
            left,
            UP,
            restart_short=True,
        )[2]
        placed, misplaced = _place_underarms(
            root_underarms, positions, work, armpits, named_left, left, override
        )
        positions.update(placed)
    # neither underarm can be one (both roots on the chest, or spilled low
    # or to the back's midline, as held hands and heavy resting arms do):
    # the arms are peeled towards the underarms' usual places
    # (the user's own underarms stay where the user put them)
    diagnostics["usual_underarms"] = bool(misplaced - set(override))
    if diagnostics["usual_underarms"]:
        usual = usual_underarms(positions["fp11"], positions["fp13"], left)
        for key, side in (("fp3", named_left), ("fp6", -named_left)):
            if key not in override:
                positions[key] = work[nearest(usual[side])]
                confidence[key] = 0.0
        misplaced = set()
    diagnostics["arms_crossed"] = crossed
    diagnostics["hands_joined"] = bool(held_elbows)
    for tip_key, joint_key in zip(TIPS["arm"], JOINTS["arm"], strict=True):
        if joint_key not in override:
            prof = named[tip_key]
            along = float(distances[prof.tip][nearest(prof.joint)])
            joint, from_bend = arm_joint(prof, along, forearm)
            positions[joint_key] = joint
            confidence[joint_key] = confidence[tip_key] * (1.0 if from_bend else 0.7)

    # a hand resting on the body spills its rings at the contact, and its
    # elbow is sought again; without an underarm to aim at (both spilled),
    # the arm keeps its first landmarks and bound ring
    skip = {
        tip_key for tip_key, under_key in (("fp1", "fp3"), ("fp4", "fp6")) if under_key in misplaced
    }
    # (a user's elbow on a spilled arm is its elbow, kept to its ellipse)
    given = {
        tip_key: override[joint_key]
        for tip_key, joint_key in (("fp1", "fp2"), ("fp4", "fp5"))
        if joint_key in override
    }
    # how far each thigh bends from the torso's axis (standing, sitting,
    # squatting: the elbows below, the waist and the thighs' tops)
    flexion = _thigh_flexions(named, positions)
    # (crossed arms swap their named sides, and held hands share one tip:
    # no side test for their elbows)
    spilled_elbows = _spilled_elbows(
        work,
        graph,
        tree,
        named,
        positions,
        distances,
        arm_axes,
        named_left,
        skip,
        given,
        forearm,
        None if crossed or held_elbows else left,
        max(flexion.values()) < THIGH_TOP_MAX_FLEXION,
        _BendMemo(graph, memo, spare, d_head),
    )
    spilled_elbows.update(held_elbows)
    for tip_key, joint_key in (("fp1", "fp2"), ("fp4", "fp5")):
        if tip_key in spilled_elbows:
            positions[joint_key] = spilled_elbows[tip_key]
    # an arm held away from the body: its underarm is where its underside
    # meets the torso (the root ring's lowest level point lies out along a
    # slanting arm); an arm held out level to the side has its armhole cut
    # through the root ring's point on the shoulder's top, and reports the
    # underside's underarm when the parts are cut
    reported: dict[str, np.ndarray] = {}
    if not (crossed or held_elbows or diagnostics["usual_underarms"]):
        for tip_key, under_key, joint_key in (("fp1", "fp3", "fp2"), ("fp4", "fp6", "fp5")):
            prof = rooted[tip_key]
            if under_key in override or under_key in misplaced or tip_key in spilled_elbows:
                continue
            found = underside_underarm(
                work, tree, positions[joint_key], prof.root_centre, prof.root_radius, UP
            )
            if found is None:
                continue
            if _held_out_sideways(positions[joint_key], prof.root_centre, left):
                reported[under_key] = found
            else:
                positions[under_key] = found
    # a hanging arm's underarm far from the usual place (its rings or branch
    # met the torso where the contact ends) is taken there, standing
    # (a sitting or squatting torso's proportions differ)
    diagnostics["hanging_underarms_moved"] = []
    if max(flexion.values()) < THIGH_TOP_MAX_FLEXION:
        usual = usual_underarms(positions["fp11"], positions["fp13"], left)
        for tip_key, under_key, side in (("fp1", "fp3", named_left), ("fp4", "fp6", -named_left)):
            if under_key in override or under_key in misplaced:
                continue
            moved = hanging_underarm(
                positions[under_key],
                named[tip_key].joint,
                work[nearest(usual[side])],
                positions["fp11"],
                positions["fp13"],
            )
            if moved is not None:
                positions[under_key] = moved
                confidence[under_key] = 0.0
                diagnostics["hanging_underarms_moved"].append(under_key)
    # peel the limbs, then find the waist on what is left (the torso and head)
    rings = {key: _anchor(work, tree, key, positions[key], nearest) for key in positions}
    labels = np.full(len(work), BACKGROUND, dtype=np.int64)
    remaining = alive.copy()
    # upper arms and thighs end at the whole ring where the limb meets the
    # torso (over the shoulder, along the groin), not at one point of it
    roots = {**named, **rooted}
    bounds = {
        part: roots[tip].bound_ring
        for part, tip in ((2, "fp1"), (4, "fp4"), (6, "fp7"), (8, "fp9"))
        if len(roots[tip].bound_ring)
    }
    confine = {part: ~beside for part in (1, 2, 3, 4)}
    # and no arm takes the torso's own surface it rests on (held hands in
    # front of the belly, an arm pressed to the side)
    shell_excess = _torso_shell_excess(work, alive, positions)
    torso_surface = shell_excess <= TORSO_SURFACE_MARGIN
    for part in (1, 2, 3, 4):
        confine[part] &= ~torso_surface
    # a spilled arm is peeled from its new elbow, without the spilled root's
    # ring, each part kept to the geodesic ellipse between its landmarks
    for part, tip_key in ((2, "fp1"), (4, "fp4")):
        if tip_key in spilled_elbows:
            bounds.pop(part, None)
    for part, inside in _spilled_confinement(graph, hand_nodes, rings, spilled_elbows).items():
        confine[part] &= inside
    peel_parts(
        graph,
        rings,
        (1, 2, 3, 4, 5, 6, 7, 8),
        labels,
        remaining,
        np.array([head_top]),
        bounds,
        confine,
    )
    # and what they hold beside the torso is upper arm, wherever the rings
    # from the hand spilled across a contact
    # (the branch on the side of the arm named left: the user may have named
    # the arms against the automatic sides)
    for side, part in ((named_left, 2), (-named_left, 4)):
        grow = remaining & (branch == side)
        labels[grow] = part
        remaining &= ~grow
    # the armholes: what lies beyond them, over the shoulder and along an
    # arm pressed to the side, is upper arm (and out of the waist's girths)
    claim_beyond_armholes(
        work,
        labels,
        remaining,
        {2: (positions["fp3"], named_left), 4: (positions["fp6"], -named_left)},
        positions["fp11"],
        positions["fp13"],
        left,
    )
    # and round the underarms the armholes lean with the arms (not where
    # an underarm was mirrored from its partner or the arms cross)
    for part, under_key, elbow_key, side in (
        (2, "fp3", "fp2", named_left),
        (4, "fp6", "fp5", -named_left),
    ):
        if not crossed and under_key not in misplaced:
            cut_armhole(
                work,
                labels,
                remaining,
                part,
                positions[under_key],
                positions[elbow_key],
                positions["fp11"],
                positions["fp13"],
                side * left,
            )
    # the arms whose hand spilled: their two parts are shared out again by
    # bone at the new elbow (the armholes and branches have added to them)
    for tip_key, parts, under_key, joint_key in (
        ("fp1", (1, 2), "fp3", "fp2"),
        ("fp4", (3, 4), "fp6", "fp5"),
    ):
        if tip_key in spilled_elbows:
            positions[joint_key] = spilled_elbows[tip_key]
            confidence[joint_key] = 0.7 * confidence[tip_key]
            bones = (work[hand_nodes[tip_key]], positions[joint_key], positions[under_key])
            split_limb_at_joint(work, labels, parts, bones)
    # and below the underarms, whatever the branches and armholes added, the
    # torso's own surface is torso (over the shoulder it is the deltoid's)
    _release_torso_surface(work, labels, remaining, torso_surface, positions)
    # and a forearm resting on the torso, cut short by all that, is what
    # stands off the torso next to the lower arm
    claim_resting_forearms(
        work,
        graph,
        labels,
        remaining,
        np.isfinite(shell_excess) & (shell_excess > OFF_TORSO_MARGIN),
        {
            1: (work[hand_nodes["fp1"]], positions["fp2"], positions["fp3"]),
            3: (work[hand_nodes["fp4"]], positions["fp5"], positions["fp6"]),
        },
        positions["fp13"] - positions["fp11"],
        RESTING_FOREARM_REACH,
    )
    # held hands lie side by side, each on its own arm's side (the nearer
    # arm's ball took most of both)
    if held_elbows:
        split_held_hands(work, labels, work[hand_nodes["fp1"]], named_left * left)
    # and round the root of an arm that kept its rings (not spilled,
    # crossed, held or mirrored), what stands a limb radius off the torso's
    # shell is that arm's (the crease is no plane)
    if not (crossed or held_elbows or diagnostics["usual_underarms"]):
        axis = positions["fp13"] - positions["fp11"]
        excess_m = shell_excess * float(np.linalg.norm(axis))
        for tip_key, under_key, joint_key, part in (
            ("fp1", "fp3", "fp2", 2),
            ("fp4", "fp6", "fp5", 4),
        ):
            if tip_key in spilled_elbows or under_key in misplaced:
                continue
            prof = rooted[tip_key]
            claim_off_the_shell(
                work,
                labels,
                remaining,
                part,
                prof.root_centre,
                prof.root_radius,
                positions[joint_key],
                axis,
                excess_m,
            )
    waist_ring = np.empty(0, dtype=np.int64)
    if "fp12" in override:
        positions["fp12"] = override["fp12"]
    else:
        # the girths count the tops of the thighs, which reach above the
        # crotch: without them the hips can look narrower than the waist
        # except a thigh folded up beside the belly (squatting), which is no hip
        hips = [part for part, angle in flexion.items() if angle < WAIST_FOLDED_THIGH]
        torso_and_hips = remaining | (alive & np.isin(labels, hips))
        positions["fp12"], waist_ring, confidence["fp12"] = waist_centre(
            work, torso_and_hips, positions["fp11"], positions["fp13"]
        )
    # knees cut through the joint, not along the foot's leaning level set
    for tip, parts, knee in (("fp7", (5, 6), "fp8"), ("fp9", (7, 8), "fp10")):
        prof = named[tip]
        bones = (distal_axis_point(prof), positions[knee], prof.root_centre)
        split_limb_at_joint(work, labels, parts, bones)
        # and a thigh keeps to a tube round its bone
        keep_to_tube(work, labels, remaining, parts[1], bones[1:], THIGH_TUBE)
    # the thighs' tops, along the groin crease and the gluteal fold, where
    # the hip is straight: bent (sitting, squatting), the foot's rings
    # already reach the fold, and the plane would take the buttock and belly
    _cut_thigh_tops(work, labels, remaining, alive, named, positions, flexion, front, left)
    rings["fp12"] = _anchor(work, tree, "fp12", positions["fp12"], nearest)
    if torso_cut == "sections":
        split_torso_by_sections(
            work,
            labels,
            remaining,
            positions["fp12"],
            positions["fp13"],
            positions["fp11"],
            work[head_top],
        )
    else:
        # the lower torso ends at the whole waist section, the head at the neck section
        peel_parts(
            graph,
            rings,
            (9,),
            labels,
            remaining,
            bounds={9: waist_ring} if len(waist_ring) else None,
        )
        if "fp13" not in override and len(neck_ring):
            rings["fp13"] = neck_ring
        split_head(graph, rings, np.array([head_top]), labels, remaining)
    labels = fill_unlabelled(work, labels)
    # and each part is one piece: the crumbs the cuts left go to the part round them
    labels = merge_stray_pieces(graph, labels)
    # an upper arm resting on the torso, hanging or crossed, is a tube
    # round its own axis, which parts it from the torso where they touch
    for under_key, joint_key, part in (("fp3", "fp2", 2), ("fp6", "fp5", 4)):
        elbow, underarm = positions[joint_key], positions[under_key]
        if crossed or arm_hangs(elbow, underarm, positions["fp11"], positions["fp13"]):
            labels = share_by_own_tube(work, labels, part, elbow, (9, 10), 10)
    positions.update(reported)
    diagnostics["head_top"] = work[head_top].tolist()
    return (
        labels,
        positions,
        {k: float(np.clip(confidence.get(k, 0.0), 0, 1)) for k in LANDMARK_KEYS},
    )


def _torso_shell_excess(work, alive, positions):
    """How far the ``alive`` points between perineum and neck lie out past the torso's shell.

    (w,) float (``inner_shell_excess``, shares of the perineum-to-neck
    length; ``inf`` outside the band): the torso's own surface lies within
    ``TORSO_SURFACE_MARGIN``; an arm or hand resting on the torso lies
    farther out, and past ``OFF_TORSO_MARGIN`` it stands off the torso.
    """
    axis = positions["fp13"] - positions["fp11"]
    along = (work - positions["fp11"]) @ axis / (axis @ axis)
    between = alive & (along > 0.0) & (along < 1.0)
    return inner_shell_excess(work, between, positions["fp11"], positions["fp13"])


def _release_torso_surface(work, labels, remaining, torso_surface, positions):
    """Give the torso's own surface below each underarm back from that side's arm, in place.

    Nodes of ``torso_surface`` (:func:`_torso_shell_excess`) labelled with an
    arm's part (1-2 for the arm of ``fp3``, 3-4 for that of ``fp6``) that
    lie below its underarm along the perineum-to-neck axis become
    unlabelled and ``remaining`` again.

    Parameters
    ----------
    work : (w, 3) float
    labels : (w,) int
    remaining : (w,) bool
    torso_surface : (w,) bool
    positions : dict
        Landmark key -> (3,) float; needs fp3, fp6, fp11 and fp13.
    """
    axis = positions["fp13"] - positions["fp11"]
    for parts, under_key in (((1, 2), "fp3"), ((3, 4), "fp6")):
        below = (work - positions[under_key]) @ axis < 0.0
        back = torso_surface & below & np.isin(labels, parts)
        labels[back] = BACKGROUND
        remaining[back] = True


def _kept_beside(work, beside, positions, foot_distances, crotch):
    """The torso beside the arms that stays no arm: ``beside`` (w,) bool, thinned.

    What stands out past the torso's own surface (``on_inner_shell``) is
    dropped: a forearm that a hand on the hip joined to the torso's rings.
    What lies nearer a foot than the crotch is kept whatever its place: a
    thigh folded up beside the belly.

    Parameters
    ----------
    work : (w, 3) float
    beside : (w,) bool
        The torso's rings beside the arm branches (``arm_branches``).
    positions : dict
        Landmark key -> (3,) float; needs fp11 and fp13.
    foot_distances : list of (w,) float
        Geodesic distance from each foot's tip.
    crotch : int
        The perineum's node.
    """
    legward = np.zeros(len(work), dtype=bool)
    for d_foot in foot_distances:
        legward |= d_foot < d_foot[crotch]
    return beside & (on_inner_shell(work, beside, positions["fp11"], positions["fp13"]) | legward)


def _place_underarms(roots, positions, work, armpits, named_left, left, override):
    """The root underarms moved up to the arm branches' starts, misplaced ones mirrored.

    The branch start is taken where it lies higher (``higher_underarm``);
    an underarm then below half the torso or near its midplane takes its
    partner's place mirrored (``mirror_misplaced_underarms``).

    Parameters
    ----------
    roots : dict
        ``"fp3"`` and ``"fp6"`` -> (3,) float: the limb roots' underarms
        (the user's where given).
    positions : dict
        Landmark key -> (3,) float; needs fp11 and fp13.
    work : (w, 3) float
    armpits : dict
        Side (+1 left of the torso, -1 right) -> node where that side's arm
        branch starts (``arm_branches``).
    named_left : int
        +1 if the arm named left (fp1-fp3) is on the torso's left, else -1.
    left : (3,) float
    override : dict
        The user's landmarks.

    Returns
    -------
    placed : dict
        ``"fp3"`` and ``"fp6"`` -> (3,) float, except where the user gave them.
    misplaced : set of str
        The underarm keys that were misplaced.
    """
    sides = {"fp3": named_left, "fp6": -named_left}
    underarms = dict(roots)
    for key, side in sides.items():
        if key not in override and side in armpits:
            underarms[key] = higher_underarm(
                underarms[key], work[armpits[side]], positions["fp11"], positions["fp13"]
            )
    placed, misplaced = mirror_misplaced_underarms(
        underarms,
        sides,
        positions["fp11"],
        positions["fp13"],
        left,
        MIN_UNDERARM_OFFSET,
    )
    return {key: xyz for key, xyz in placed.items() if key not in override}, misplaced


def _cut_thigh_tops(work, labels, remaining, alive, named, positions, flexion, front, left):
    """Cut each straight thigh's top at its oblique plane (``peel.cut_thigh_top``), in place.

    A thigh bent from the torso's axis (``flexion``, from
    :func:`_thigh_flexions`) by ``THIGH_TOP_MAX_FLEXION`` or more is left
    as it is. The plane decides within ``THIGH_TOP_REACH`` root
    radii of the root ring's centre, on the thigh's own side of the
    perineum (whatever the user named the legs).
    """
    torso_axis = positions["fp13"] - positions["fp11"]
    for part, tip in ((6, "fp7"), (8, "fp9")):
        prof = named[tip]
        if flexion[part] >= THIGH_TOP_MAX_FLEXION:
            continue
        side = left if (prof.root_centre - positions["fp11"]) @ left >= 0 else -left
        plane = thigh_top_plane(prof.root_centre, prof.root_radius, torso_axis, front, side)
        near = np.linalg.norm(work - prof.root_centre, axis=1) < THIGH_TOP_REACH * prof.root_radius
        region = alive & near & ((work - positions["fp11"]) @ side > 0.0)
        cut_thigh_top(work, labels, remaining, part, plane, region)


def _leg_root_floor(head_distance):
    """Metres from a foot before which its leg's root is not sought.

    ``LEG_HEAD_SHARE`` of the foot's geodesic distance to the head, at least
    ``MIN_ROOT_DISTANCE["leg"]`` (that alone where the head is out of reach).
    """
    floor = MIN_ROOT_DISTANCE["leg"]
    if np.isfinite(head_distance):
        floor = max(floor, LEG_HEAD_SHARE * float(head_distance))
    return floor


def _straight_knee_distance(head_distance):
    """Metres from the toes to a straight leg's knee: ``KNEE_HEAD_SHARE`` of the way to the crown.

    None (the share of the leg's own length) where the head is out of reach.
    """
    if not np.isfinite(head_distance):
        return None
    return KNEE_HEAD_SHARE * float(head_distance)


def _thigh_flexions(named, positions):
    """Thigh part id (6, 8) -> radians between the thigh and the torso's axis.

    The thigh runs from its knee to its root ring's centre, the torso's axis
    from the perineum to the neck. A thigh folded by ``WAIST_FOLDED_THIGH``
    or more (squatting) lies up beside the belly and is no hip for the
    waist's girths; one bent by ``THIGH_TOP_MAX_FLEXION`` or more keeps its
    top as the rings found it.
    """
    torso_axis = positions["fp13"] - positions["fp11"]
    return {
        part: _angle(named[tip].root_centre - positions[knee], torso_axis)
        for part, tip, knee in ((6, "fp7", "fp8"), (8, "fp9", "fp10"))
    }


def _held_out_sideways(elbow, root, left):
    """Whether an upper arm (elbow to root ring centre) is held out level to the side.

    Its armhole plane (:func:`pcseg.peel.cut_armhole`) parts the arm from the
    torso best through the root ring's level point on the shoulder's top:
    through the armpit's crease (``underside_underarm``) it takes the torso
    (T-pose cases -0.006 to -0.028 on three development sets, one +0.009).
    """
    arm = (root - elbow) / max(float(np.linalg.norm(root - elbow)), 1e-12)
    return abs(float(arm @ UP)) < SIDEWAYS_LEVEL and abs(float(arm @ left)) > SIDEWAYS_SHARE


def _held_by_user(left_hand, right_hand):
    """Whether the user's two hands (``(3,)`` working points) lie together, as held hands do."""
    return float(np.linalg.norm(np.asarray(left_hand) - np.asarray(right_hand))) < USER_HELD_GAP


def _arms_named_by_forearms(
    work, graph, named, positions, distances, d_head, forearm, left, may_swap, override
):
    """Crossed arms and held hands, which the arms' roots name wrong.

    The arms were named by their roots' sides. With the arms crossed, each
    hand's rings spill onto the other arm's root, so both names are wrong;
    the forearms still run to their own elbows' sides, and the two hands
    (``named`` and ``positions`` of ``fp1``, ``fp4``) swap, if ``may_swap``
    and both hands are held before the chest (``CROSSED_HANDS_RISE``).
    The roots keep naming the shoulders (underarms, armholes, branches).

    Held hands leave one tip for both, and the other "hand" is the next tip
    farthest from the head: its own elbow. They are looked for first, as
    the forearms of held hands run to either side like crossed ones. Both
    lower arms then start at the held hands, and that arm is peeled as a
    spilled one from its elbow (the user's, if given).

    Returns
    -------
    crossed : bool
    hand_nodes : dict
        Hand key -> the working node its lower arm starts from.
    held_elbows : dict
        Hand key -> (3,) float, the elbow of the arm whose "hand" was it.
    """
    far_key, near_key = sorted(TIPS["arm"], key=lambda k: -d_head[named[k].tip])
    far_tip, near_tip = named[far_key].tip, named[near_key].tip
    elbow = held_hand_elbow(
        work, distances[far_tip], d_head, far_tip, near_tip, forearm, positions["fp13"], left
    )
    if elbow is not None:
        elbow = override.get(JOINTS["arm"][TIPS["arm"].index(near_key)], elbow)
        if near_key not in override:
            positions[near_key] = work[far_tip].copy()
        return False, {far_key: far_tip, near_key: far_tip}, {near_key: elbow}
    crossed = False
    rise = [
        (positions[key] - positions["fp11"]) @ UP / ((positions["fp13"] - positions["fp11"]) @ UP)
        for key in TIPS["arm"]
    ]
    if may_swap and min(rise) >= CROSSED_HANDS_RISE:
        sides = [
            forearm_side(
                work,
                graph,
                distances[named[key].tip],
                named[key].tip,
                forearm,
                positions["fp13"],
                left,
            )
            for key in TIPS["arm"]
        ]
        crossed = sides == [-1, 1]
        if crossed:
            named["fp1"], named["fp4"] = named["fp4"], named["fp1"]
            positions["fp1"], positions["fp4"] = positions["fp4"], positions["fp1"]
    return crossed, {key: named[key].tip for key in TIPS["arm"]}, {}


def _spilled_elbows(
    work,
    graph,
    tree,
    named,
    positions,
    distances,
    arm_axes,
    named_left,
    skip,
    given,
    reach,
    left=None,
    standing=True,
    bends=None,
):
    """The elbows of the arms whose hand spilled its rings at a contact.

    A hand resting on the body spills its rings at the contact: its root
    then lies far from the underarm, or nearer the hand than a forearm's
    length, and its elbow (a bend or a share of too short a root distance)
    is wrong too. The head's arm branch, which no contact shortens, bends
    at the elbow or ends there (not within ``OTHER_HAND_CLEARANCE`` of the
    other hand's tip: crossed arms' hand grasping the upper arm); failing
    that, the hand's ring at the forearm's length ``reach`` (metres, scaled
    by the torso) holds it, then a bent HKS candidate a forearm from the
    hand (``bent_elbow``; ``bends``, a ``_BendMemo``, says which are bent;
    only given ``left``: crossed arms' hands grasp the other arm's elbow),
    and failing that, if ``standing`` (a straight arm whose hand rests
    on the thigh: the ring lies on the hip), the point ``reach`` from the
    hand's tip straight towards the underarm. Not on a bent thigh, where
    the resting hand lies forward and the elbow is bent.
    Given ``left``, the person's left, an answer nearer the torso's
    midplane on its own side than ``MIN_ELBOW_OFFSET`` of the torso is
    no elbow (a heavy belly's ring, under arms resting on it): the next
    answer, else the arm keeps its first elbow. A spilled arm in ``given``
    (hand key -> the user's elbow (3,) float) has that elbow.

    Returns
    -------
    elbows : dict
        Hand key (``fp1``, ``fp4``) -> (3,) float, for the spilled arms not in ``skip``.
    """
    elbows = {}
    for tip_key, under_key, side in (("fp1", "fp3", named_left), ("fp4", "fp6", -named_left)):
        prof = named[tip_key]
        offset = float(np.linalg.norm(prof.root_centre - positions[under_key]))
        spilled = offset > SPILLED_ROOT_OFFSET * prof.root_radius or prof.root_distance < reach
        if tip_key in skip or not spilled:
            continue
        if tip_key in given:
            elbows[tip_key] = np.asarray(given[tip_key], float)
            continue
        axis = arm_axes.get(side, np.empty((0, 3)))
        along = distances[prof.tip][tree.query(axis)[1]] if len(axis) else np.empty(0)
        own_side = None if left is None else side * left
        other_hand = work[named["fp4" if tip_key == "fp1" else "fp1"].tip]
        elbow = elbow_on_branch(axis, along, reach)
        if elbow is not None and np.linalg.norm(elbow - other_hand) < OTHER_HAND_CLEARANCE:
            elbow = None
        if elbow is None or not _beside_torso(elbow, positions, own_side):
            elbow = elbow_at_reach(work, graph, distances[prof.tip], reach, positions[under_key])
        # (not for crossed arms: a hand grasps the other arm by its elbow)
        usable = bends is not None and own_side is not None
        if usable and (elbow is None or not _beside_torso(elbow, positions, own_side)):
            elbow = bent_elbow(
                work,
                distances[prof.tip],
                bends.d_head,
                prof.tip,
                bends.candidates,
                bends.bent(),
                reach,
            )
        if standing and (elbow is None or not _beside_torso(elbow, positions, own_side)):
            elbow = _straight_arm_elbow(work[prof.tip], positions[under_key], reach)
        if elbow is not None and _beside_torso(elbow, positions, own_side):
            elbows[tip_key] = elbow
    return elbows


class _BendMemo:
    """Which spare HKS candidates are bends (``bent_tip``), found when first asked.

    ``distances`` is the ``DistanceMemo`` of ``graph`` that chose the tips
    (it holds the candidates' distances already); ``d_head`` (w,) float.
    """

    def __init__(self, graph, distances, candidates, d_head):
        self.graph, self.distances, self.d_head = graph, distances, d_head
        self.candidates = np.asarray(candidates, dtype=np.int64)
        self._bent = None

    def bent(self) -> np.ndarray:
        """(c,) bool, one per candidate."""
        if self._bent is None:
            rows = self.distances(self.candidates)
            self._bent = np.array([bent_tip(self.graph, row, self.d_head) for row in rows], bool)
        return self._bent


def _straight_arm_elbow(tip, underarm, reach):
    """The elbow of a straight arm: ``reach`` metres from the hand's tip towards the underarm."""
    span = underarm - tip
    length = float(np.linalg.norm(span))
    if length <= reach:
        return None
    return tip + reach * span / length


def _beside_torso(xyz, positions, own_side):
    """Whether ``xyz`` lies ``MIN_ELBOW_OFFSET`` of the torso or more out on ``own_side``.

    ``own_side`` (3,) points to the side (None: no test, True); the midplane
    holds the perineum-to-neck axis.
    """
    if own_side is None:
        return True
    axis = positions["fp13"] - positions["fp11"]
    length = float(np.linalg.norm(axis))
    out = perpendicular_unit(own_side, axis)
    return float((np.asarray(xyz) - positions["fp11"]) @ out) > MIN_ELBOW_OFFSET * length


def _spilled_confinement(graph, hands, rings, spilled_elbows):
    """Keep each part of a spilled arm to the geodesic ellipse between its landmarks.

    A ball round the hand crosses the contact, one round the elbow reaches
    to the spilled root's ring. Where two spilled arms' ellipses overlap
    (joined hands), a node goes to the arm it lies more nearly between the
    landmarks of, whichever is peeled first.

    Returns
    -------
    inside : dict
        Part id (1-4) -> (w,) bool, for the parts of the spilled arms.
    """
    excess = {}
    for tip_key, under_key, joint_key, part in (("fp1", "fp3", "fp2", 2), ("fp4", "fp6", "fp5", 4)):
        if tip_key in spilled_elbows:
            excess[part - 1] = detour(graph, np.array([hands[tip_key]]), rings[joint_key])
            excess[part] = detour(graph, rings[joint_key], rings[under_key])
    inside = {}
    for part, other in ((1, 3), (2, 4), (3, 1), (4, 2)):
        if part in excess:
            inside[part] = excess[part] <= SPILLED_DETOUR["lower" if part in (1, 3) else "upper"]
            if other in excess:
                inside[part] &= excess[part] <= excess[other]
    return inside


def _choose_tips(
    work, graph, alive, candidates, persistence, diagnostics, warn=True, distances=None
):
    """``choose_body_tips`` on the live candidates, with the far points if HKS missed a tip.

    Returns its (roles, tips (5,), distances (5, w), confidence); ``warn``
    logs the fallbacks taken (they are in ``diagnostics`` either way).
    ``distances`` is a ``DistanceMemo`` of ``graph`` to reuse (the choice
    is made once per up axis tried).
    """
    warning = log.warning if warn else log.debug
    distances = DistanceMemo(graph) if distances is None else distances
    pool, persistence = _live_candidates(work, candidates, persistence, alive)
    try:
        roles, tips, tip_d, role_conf = choose_body_tips(
            work, graph, pool, persistence, UP, distances=distances(pool)
        )
        # the legs are alike, so the feet lie alike far from the head
        # (contacts only shorten paths): a much nearer "foot" is a buttock
        # or a knee that took the place of a foot HKS missed
        from_head = tip_d[list(roles["feet"]), tips[roles["head"]]]
        if from_head.min() < FOOT_SYMMETRY * from_head.max():
            raise ValueError("one foot lies much nearer the head than the other")
    except ValueError as reason:  # HKS missed a tip: add geodesic far points to the pool
        extra = _geodesic_far_points(distances, alive, 8)
        diagnostics["extremity_fallback"] = str(reason)
        warning("HKS candidates: %s; adding geodesic far points", reason)
        wider = np.concatenate([pool, extra])
        try:
            roles, tips, tip_d, role_conf = choose_body_tips(
                work,
                graph,
                wider,
                np.concatenate([persistence, np.ones(len(extra))]),
                UP,
                distances=distances(wider),
            )
        except ValueError:
            # two slim candidates can be one hand (fingertips and wrist)
            # while the other hand has none: then it is the thickness rule
            # that fails, and HKS's own candidates are taken without it
            warning("no two slim hands among the far points either; any thickness will do")
            diagnostics["extremity_fallback"] += "; hands of any thickness"
            try:
                roles, tips, tip_d, role_conf = choose_body_tips(
                    work,
                    graph,
                    pool,
                    persistence,
                    UP,
                    max_hand_thickness=np.inf,
                    distances=distances(pool),
                )
            except ValueError:
                raise InputError(
                    "could not find five extremities (head, hands, feet) on this body"
                ) from None
    return roles, tips, tip_d, role_conf


def _upright_axis(prepared, graph, alive, candidates, persistence, distances):
    """The guessed up axis, or another along which the head stands better over the feet.

    A crouching body can be deeper than it is tall, and its longest extent
    is then no guide. HKS and geodesics do not depend on the frame, so the
    tips are chosen again (as ``_choose_tips`` chooses them, with its
    fallbacks) with each axis as up, and the axis kept under which the
    head is most nearly above the feet (``head_over_feet``), if that is at
    least ``UPRIGHT``; otherwise the guess stands (``distances``, a
    ``DistanceMemo`` of ``graph``, serves every axis). An axis under which a
    foot lies no farther from the head than a hand (geodesic) does not
    count: the legs are longer than the arms, and contacts shorten both.
    An upright guess gives way only to an axis under which the head also
    lies no lower in the body's height: standing or sitting, nothing but a
    raised hand is above the head. (A heavy squat deeper than tall, under
    its longest extent, passed at 0.86-0.96 with its arms taken for the
    legs; its true axis scored 0.95-0.99. A seated body's knees, held
    forward, stood over its feet at 0.97 under its front axis, its head at
    0.96 under the true one, the head then 0.85 of the way up.)

    Returns
    -------
    up_axis : str
        An input axis, as ``PreparedScan.up_axis``.
    """

    def uprightness(axis):
        """The head's lean over the feet and its share of the body's height."""
        work = prepared.working_points @ prepared.rotation @ up_rotation(axis).T
        try:  # the tips as the segmentation would choose them, fallbacks and all
            roles, tips, tip_d, _ = _choose_tips(
                work, graph, alive, candidates, persistence, {}, False, distances
            )
        except InputError:
            return -1.0, 0.0
        from_head = tip_d[roles["head"]]
        if min(from_head[tips[i]] for i in roles["feet"]) <= max(
            from_head[tips[i]] for i in roles["hands"]
        ):
            return -1.0, 0.0
        height = work[alive] @ UP
        head = (work[tips[roles["head"]]] @ UP - height.min()) / np.ptp(height)
        return head_over_feet(work, tips[roles["head"]], tips[list(roles["feet"])], UP), head

    guess = prepared.up_axis
    scores = {axis: uprightness(axis) for axis in "xyz" if axis != guess.lstrip("-")}
    scores[guess] = uprightness(guess)
    cosine, head = scores[guess]
    rivals = [
        axis
        for axis, (c, h) in scores.items()
        if c >= UPRIGHT and c > cosine and (cosine < UPRIGHT or h >= head)
    ]
    return max(rivals, key=lambda axis: scores[axis][0]) if rivals else guess


def _live_candidates(work, candidates, persistence, alive):
    """The candidates (c,) int on the main component, with their persistence (c,) float.

    One off it but within ``ISLAND_REACH`` of it stands on its nearest node.
    """
    pool = np.asarray(candidates, dtype=np.int64).copy()
    persistence = np.asarray(persistence, dtype=float)
    off = np.flatnonzero(~alive[pool])
    if len(off) and alive.any():
        live = np.flatnonzero(alive)
        gap, near = cKDTree(work[live]).query(work[pool[off]])
        pool[off] = np.where(gap <= ISLAND_REACH, live[near], pool[off])
    keep = alive[pool]
    return pool[keep], persistence[keep]


def _angle(a, b):
    """Angle in radians between two (3,) vectors."""
    cosine = float(a @ b) / max(float(np.linalg.norm(a) * np.linalg.norm(b)), 1e-12)
    return float(np.arccos(np.clip(cosine, -1.0, 1.0)))


def _anchor(work, tree, key, xyz, nearest):
    if key in SURFACE_LANDMARKS:
        return np.array([nearest(xyz)])
    return anchor_ring(work, xyz, tree)


def _geodesic_far_points(distances, alive, n):
    """``n`` nodes by farthest-point sampling in the geodesic metric; (n,) int.

    ``distances`` is a ``DistanceMemo`` of the graph.
    """
    start = int(np.flatnonzero(alive)[0])
    d = distances(start)
    chosen = []
    far = np.where(alive & np.isfinite(d), d, -1)
    for _ in range(n):
        node = int(np.argmax(far))
        chosen.append(node)
        d_new = distances(node)
        far = np.minimum(far, np.where(np.isfinite(d_new), d_new, -1))
    return np.asarray(chosen, dtype=np.int64)
