"""Choosing the 13 semantic landmarks of Table 1 automatically.

The paper picks its 13 semantic points by hand from the HKS candidates; here
they are found from the body's geodesic structure, on working points in
metres with +z up (see :mod:`pcseg.prepare`):

1. *Extremities and which is which* (:func:`choose_body_tips`). Among the HKS
   candidates the feet are the two lowest, the head the highest persistent
   one unless a much thinner one rises above it (a raised hand), the hands the
   two farthest from the head that are clearly thinner than the head. Each
   tip then moves to the far end of its protrusion (:func:`refine_tips`); a
   hand moves no farther than a hand's length.
2. *Limbs.* From each tip, level-set rings of geodesic distance trace the limb
   (:mod:`pcseg.levelsets`): the ring radius jumps where the limb joins the
   torso (its root: underarm, crotch), and the axis bends at the elbow or
   knee; a straight limb puts the joint at its anthropometric share of the
   tip-to-root length (an arm at the longer of that and a forearm,
   :func:`arm_joint`; a leg, when the caller gives it, at a share of the
   way from the toes to the crown). A hand resting on the body spills its rings there;
   its elbow is then where the head's arm branch bends or ends
   (:func:`elbow_on_branch`), else on the ring one forearm's length from the
   hand (:func:`elbow_at_reach`), and a spilled underarm is its partner's
   mirror image (:func:`mirror_misplaced_underarms`). Under an arm held
   away from the body the underarm is where the arm's underside meets the
   torso's wall (:func:`underside_underarm`).
3. *Left and right.* Feet point forward: the toe tips lie in front of the
   ankles, which gives the facing direction, and the person's left is
   ``up x front``. A limb's side is the side of its root, not of its tip, so
   crossed arms keep their names.
4. *Torso.* The perineum is where the two feet's wavefronts meet (the
   lowest point of the crotch); the neck the base of the narrowest ring
   below the head; the waist line point the centre of the narrowest torso
   slice between them, each slice's girth that of its innermost shell
   (:func:`inner_shell_radius`), so arms resting on the torso do not count.
   A leg's root is sought again past the crotch when the rings fanning
   round a bent knee were taken for it.
5. *The arms seen from the head* (:func:`arm_branches`). Below the armpits
   the head's level sets split into a ring per free arm beside the torso's;
   those branches survive a hand resting on the body, which the hand's own
   rings do not. The torso's ring beside them, and the torso's own surface
   the arms may not take, are the points on its innermost shell
   (:func:`on_inner_shell`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from .frame import elevation, perpendicular_unit
from .geodesic import largest_components, pca_normals
from .levelsets import Rings, bend_angles, first_jump, level_set_rings, spreading_onset

__all__ = [
    "LimbProfile",
    "choose_body_tips",
    "head_over_feet",
    "usual_underarms",
    "hanging_underarm",
    "refine_tips",
    "tip_thickness",
    "limb_profile",
    "joint_search_window",
    "kneecap_knee",
    "facing_direction",
    "perineum_node",
    "neck_centre",
    "waist_centre",
    "JOINT_SHARE",
    "arm_joint",
    "MIN_BEND_REACH",
    "arm_branches",
    "bent_elbow",
    "distal_axis_point",
    "higher_underarm",
    "ring_underarm",
    "underside_underarm",
    "elbow_at_reach",
    "FOREARM_SHARE",
    "HANGING_ARM",
    "arm_hangs",
    "TORSO_SHARE",
    "HAND_REFINE_LIMIT",
    "HAND_MAX_THICKNESS",
    "MIN_UNDERARM_HEIGHT",
    "elbow_on_branch",
    "forearm_side",
    "held_hand_elbow",
    "HELD_HANDS",
    "mirror_misplaced_underarms",
]

log = logging.getLogger(__name__)

#: tip-to-joint share of the tip-to-root geodesic length of a straight limb,
#: from segment lengths as fractions of stature (Drillis & Contini): arm =
#: hand 0.108 + forearm 0.146 over + upper arm 0.186; leg = foot-to-ankle
#: 0.12 + shank 0.246 over + thigh to crotch 0.185.
JOINT_SHARE = {"arm": 0.58, "leg": 0.665}
#: hand tip to elbow, as a share of stature (hand 0.108 + forearm 0.146).
FOREARM_SHARE = 0.254
#: neck base to crotch, as a share of stature (about 0.84 down to 0.47).
TORSO_SHARE = 0.37

#: a limb axis that turns by more than this (radians) is bent at that ring.
BEND_THRESHOLD = np.radians(30.0)
#: a leg's, higher: near the crotch the rings of a straight leg tilt, and
#: their centres swerve by up to 43 degrees (standing postures, 288 legs of
#: three development sets; a "bend" there put the knee 6-11% of stature
#: up the thigh), while sitting and squatting knees turn by 50 to 113 (one
#: of 64 by 35). A leg bent less keeps its knee at its share of the leg.
LEG_BEND_THRESHOLD = np.radians(45.0)

#: an arm's bend nearer the hand than this many forearm lengths is no
#: elbow (``arm_joint``); on the development cases 0.5, 0.6 and 0.7 gave the
#: same labels (with either fallback, the share alone or the longer length)
MIN_BEND_REACH = 0.6

#: the shares of the tip-to-root length searched for the joint's bend, past
#: the wrist's or the ankle's (0.25 and 0.22 of it, same sources)
BEND_WINDOW = {"arm": (0.35, 0.85), "leg": (0.45, 0.85)}
#: metres from the tip before which no joint bend is searched: past the
#: ankle's bend seen from the toes (foot to ankle 0.12 of stature, 0.18-0.24 m
#: for adults, plus the 0.08 m over which bends are measured); a folded
#: leg's early root would otherwise bring the ankle into the window
MIN_BEND_DISTANCE = {"arm": 0.0, "leg": 0.38}

#: a hand's thickness (``tip_thickness``) is below this share of the head's:
#: free hands measure 0.3-0.4 of it, hands pressed on the hip up to 0.9;
#: the buttock, crotch and shoulders 0.95 and more (dev-set candidates).
HAND_MAX_THICKNESS = 0.92
#: metres a hand's tip may move to its extremity proper: the back of the
#: hand lies less than a hand's length (0.108 of stature) from the fingertip.
HAND_REFINE_LIMIT = 0.15
#: hands are taken first among the candidates found at 6 of the 8
#: diffusion times or more, then at 3 or more, then at any: a free hand
#: persists like a foot or the head; a squat's knee, far from the head
#: too, is found at 3 of 8.
HAND_TIERS = (0.75, 3.0 / 8.0, 0.0)
#: with a raised hand above it, the head is the thickest candidate found at
#: this share of the diffusion times or more (the head chosen was found at
#: all 8 in each of 198 development scans); a heavy body's seat, found at
#: 4 of 8, can be thicker.
HEAD_PERSISTENCE = 0.75
#: a hand candidate lies on the way from the head to another one, and is no
#: hand, when that one is more than ``beyond`` metres farther from the head
#: and the path through it is at most ``slack`` longer (share) than the
#: shortest: an elbow, or a wrist, on the way to the fingertips
HAND_ON_THE_WAY = {"beyond": 0.1, "slack": 0.05}
#: a hand lies beyond its own elbow, at least this share of the head's
#: geodesic distance to the feet away from the head: the HKS candidates on
#: the true hands of 374 development scans lie at 0.376 or more (crossed
#: arms, the hands against the upper arms), the shoulders once taken for
#: the hands of seated bodies at 0.26-0.32.
HAND_MIN_REACH = 1.0 / 3.0
#: a candidate whose rings part into two tubes is a bend of a limb, no hand:
#: an elbow held out (hands on the hips) or a knee. The rings from
#: ``rings[0]`` metres on (past half an arm's girth) to ``rings[1]`` hold
#: two pieces, the smaller at least ``pieces`` of the larger and neither
#: more than ``growth`` times the nodes of the tip's cap (the rings
#: ``cap`` metres away), on ``run`` rings in a row: a tube keeps its
#: girth, while a hand pressed on a hip spreads its rings over the hip.
#: One of the tubes leads no nearer the head than ``toward`` of the ring's
#: distance: held hands part into two forearms as well, and both lead back
#: towards the head.
#: Of the HKS candidates on 770 development scans, within 10 cm of a true
#: hand 7 of 1,489 are bent (all seated, a hand on the thigh), within 10 cm
#: of the elbows of hands on hips 129 of 147.
BENT_TIP = {
    "rings": (0.16, 0.30),
    "run": 4,
    "pieces": 0.4,
    "growth": 1.5,
    "cap": (0.04, 0.08),
    "toward": 0.5,
}
#: an underarm lower than this share of the perineum-to-neck axis is not at
#: the shoulder: the hand's rings spilled at a contact (a hand on the knee).
MIN_UNDERARM_HEIGHT = 0.5
#: where the underarms usually are, as shares of the crotch-to-neck length:
#: height above the crotch (axilla height about 0.73 of stature, crotch 0.47,
#: over a torso of 0.37), and offset to either side (half a chest breadth of
#: about 0.17 of stature); the truths of the development cases lie at
#: 0.62-0.68 and 0.14-0.26
USUAL_UNDERARM = {"height": 0.7, "offset": 0.22}
#: an arm hangs when its elbow lies this far below its underarm (elevation
#: over the plane normal to the torso axis; the true arms of 3 development
#: sets hang at -56 to -71 degrees with arms down, -53 to -69 hands joined,
#: -31 to -63 walking; A-pose -13 to -34, hands on hips -16 to -37)
HANGING_ARM = np.radians(-50.0)
#: a hanging arm's underarm found farther than this share of the
#: perineum-to-neck length from its usual place (``usual_underarms``) is
#: taken there (``hanging_underarm``): its rings and branch met the torso
#: at a contact
HANGING_UNDERARM_REACH = 0.1

#: held hands against their elbow, taken for the other hand (``held_hand_elbow``):
#: the elbow lies ``apart`` forearm lengths from the hands along the body,
#: at least ``rise`` forearm lengths nearer the head, and the hands lie at
#: most ``midline`` times as far from the body's midline as it does.
#: Development cases (seeds 101, 17171): held hands 0.85-1.20 forearms
#: apart, 0.31-0.57 nearer, midline share 0.0-0.54; crossed arms' hands
#: share 0.8-1.2; hands on the hips 0.01-0.15 nearer.
HELD_HANDS = {"apart": (0.7, 1.4), "rise": 0.25, "midline": 0.6}

RING_STEP = 0.02  # metres
#: an arm branch of the head's wavefront lost within this many bands of its
#: start is no arm (half of a band split at the shoulders, a short bulge)
#: and, when asked, is forgotten and sought again below.
MIN_BRANCH_BANDS = 3
#: geodesic metres between a hand candidate and either foot (two foot lengths).
FOOT_CLEARANCE = 0.5
#: shortest tip-to-root length of a limb, metres (a small adult's hand+forearm,
#: or foot+shank); roots are not searched nearer the tip.
MIN_ROOT_DISTANCE = {"arm": 0.30, "leg": 0.40}
MAX_LIMB_LENGTH = {"arm": 1.1, "leg": 1.4}
#: limb radii between the root and where the rings visibly spread: an arm
#: meets the torso in a tilted ring (armpit first), a leg at the crotch only
#: after the outer hip has started to spread, so nothing is taken back there.
ROOT_BACKOFF = {"arm": 1.0, "leg": 0.0}
#: the top of the limb over which its root radius is measured, metres.
ROOT_RADIUS_SPAN = 0.10
#: a spreading that shrinks back below this share of its peak is a bent joint.
RELAPSE = 0.7
#: metres of foot-to-foot geodesic length over the shortest that the crotch may lie at.
PERINEUM_SLACK = 0.2
#: least share of the crown-to-toes geodesic distance between the crown and the
#: crotch (measured 0.50-0.75 over 132 development scans, every posture): thighs
#: pressed together put both legs' root rings off the midline, and the
#: equidistant points between them can lie up at the neck.
PERINEUM_HEAD_SHARE = 0.4
#: limb radii past the spreading onset where the part ends (its bound ring).
BOUND_EXTEND = {"arm": -1.0, "leg": 0.7}


@dataclass
class LimbProfile:
    """What the rings from one tip say about its limb.

    Attributes
    ----------
    tip : int
        Node of the tip.
    root_ring : (r,) int
        Nodes of the last limb ring before the torso.
    bound_ring : (r,) int
        Nodes of the ring where the limb's top part (upper arm, thigh) ends.
    root_distance : float
        Geodesic distance from the tip to the root ring, metres.
    root_centre : (3,) float
        Centre of the root ring (shoulder or hip side).
    root_radius : float
        Median ring radius over the last ``ROOT_RADIUS_SPAN`` of the limb
        before its root ring, metres.
    joint : (3,) float
        Elbow or knee centre.
    joint_from_bend : bool
        Whether the joint was found from a bend (else from the share).
    root_jump : float
        How many times thicker the torso ring is than the limb (confidence cue).
    rings : Rings
    """

    tip: int
    root_ring: np.ndarray
    bound_ring: np.ndarray
    root_distance: float
    root_centre: np.ndarray
    root_radius: float
    joint: np.ndarray
    joint_from_bend: bool
    root_jump: float
    rings: Rings = field(repr=False)


def distal_axis_point(profile: LimbProfile) -> np.ndarray:
    """A point on the distal bone's axis: the ring centre halfway to the joint; (3,) float."""
    centres = profile.rings.centres
    valid = np.flatnonzero(np.isfinite(centres[:, 0]))
    joint_ring = valid[np.argmin(np.linalg.norm(centres[valid] - profile.joint, axis=1))]
    return centres[valid[np.argmin(np.abs(valid - joint_ring // 2))]]


#: cosine between the surface normal and the up axis from which a root
#: ring's point lies on a level stretch (the arm's underside, the arch of
#: the armpit), not down the torso's side.
LEVEL_NORMAL = 0.85

#: cosine between a root ring's axis and the up axis below which the ring
#: stands upright (its arm within 45 degrees of level).
UPRIGHT_RING = np.cos(np.radians(45.0))

#: neighbours whose spread gives a point's surface normal.
NORMAL_NEIGHBOURS = 20


def ring_underarm(
    points: np.ndarray,
    tree: cKDTree,
    ring: np.ndarray,
    shoulder_mid: np.ndarray,
    up: np.ndarray,
    level: float | None = None,
) -> int:
    """The underarm on an arm's root ring: its lowest point where the surface lies level.

    The root ring of an arm held out sags over the armpit's rounded corner
    and down the torso's side, where the surface stands upright; the
    underarm (the lowest point of the arm/torso boundary) lies where the
    corner has turned level under the arm. Of the ring's points on a level
    surface (normal within ``level`` of ``up``), the one lowest and nearest
    the shoulders' midline (``shoulder_mid``, across ``up``) is taken; with
    none level, the same of all.

    Parameters
    ----------
    points : (w, 3) float
    tree : cKDTree
        Of ``points``.
    ring : (r,) int
        Root ring nodes (not empty; under three, the lowest is taken).
    shoulder_mid : (3,) float
    up : (3,) float
        Unit.
    level : float, optional
        Defaults to ``LEVEL_NORMAL``.

    Returns
    -------
    node : int
    """
    level = LEVEL_NORMAL if level is None else level
    xyz = points[ring]
    offset = xyz - shoulder_mid
    radial = np.linalg.norm(offset - np.outer(offset @ up, up), axis=1)
    score = xyz @ up + radial
    if len(ring) < 3:
        return int(ring[np.argmin(score)])
    _, near = tree.query(xyz, k=min(NORMAL_NEIGHBOURS, len(points)))
    normals, _ = pca_normals(points[near])
    flat = np.abs(normals @ up) > level
    # only a ring that stands upright (an arm held out, not raised or
    # hanging) sags down the torso's side
    across = pca_normals(xyz[None])[0][0]
    if abs(across @ up) < UPRIGHT_RING and flat.any():
        return int(ring[flat][np.argmin(score[flat])])
    return int(ring[np.argmin(score)])


def higher_underarm(
    underarm: np.ndarray, armpit: np.ndarray, perineum: np.ndarray, neck: np.ndarray
) -> np.ndarray:
    """The better of two underarm estimates that both err low; (3,) float.

    The limb root's underarm sinks where the hand's rings spill across a
    contact; the arm branch's start (:func:`arm_branches`) sits a little
    below the armpit, where the head's bands part. The higher along the
    torso axis (perineum to neck) is nearer, unless it is not below the neck
    base: a branch that starts above it did not start at an armpit.

    Parameters
    ----------
    underarm, armpit : (3,) float
        The limb root's underarm and where the arm branch starts.
    perineum, neck : (3,) float
    """
    axis = neck - perineum
    if (armpit - underarm) @ axis > 0 > (armpit - neck) @ axis:
        return armpit
    return underarm


#: how far below the upper arm's underside, in arm radii, the line runs
#: that meets the torso's wall under an arm held away from the body.
UNDERSIDE_GAP = 0.8

#: the upper arm's elevation (radians, elbow over root) within which its
#: underside runs into the torso's side: lower, the arm hangs along the
#: torso; higher, it is raised.
UNDERSIDE_ELEVATION = (np.radians(-50.0), np.radians(20.0))

#: where along the elbow-to-root line (0 at the elbow, 1 at the root
#: ring's centre) the underside must meet the torso for the meeting to be
#: the armpit, not a hip, thigh or chest the arm lies over.
UNDERSIDE_ENTRY = (0.8, 1.3)

#: radius round the armpit's corner, in arm radii, in which its crease is
#: sought.
UNDERSIDE_CREASE_REACH = 1.0


def underside_underarm(
    points: np.ndarray,
    tree: cKDTree,
    elbow: np.ndarray,
    root: np.ndarray,
    radius: float,
    up: np.ndarray,
    step: float = 0.005,
) -> np.ndarray | None:
    """The underarm where the upper arm's underside runs into the torso; (3,) float or None.

    The underarm is the lowest point of the arm/torso boundary. Under an
    arm held away from the body that is the armpit's corner, where the
    arm's lowest line meets the torso's wall. A line ``UNDERSIDE_GAP`` arm
    radii below the underside, from the elbow towards the root, runs in
    the gap under the arm until it meets the wall (comes within half that
    offset of a point, in steps of ``step``). The corner lies at the
    underside's height there, and the crease within
    ``UNDERSIDE_CREASE_REACH`` radii of it where the surface has turned
    halfway from the wall to the underside (normal halfway between the
    two).

    None when the arm is not held away: its elevation outside
    ``UNDERSIDE_ELEVATION`` (hanging, raised), the line never clear of the
    body before ``UNDERSIDE_ENTRY[0]`` (an arm resting on the body), or
    meeting it outside ``UNDERSIDE_ENTRY`` (a hip, a thigh or the chest
    under the arm).

    Parameters
    ----------
    points : (w, 3) float
    tree : cKDTree
        Of ``points``.
    elbow, root : (3,) float
        The elbow and the centre of the arm's root ring.
    radius : float
        The upper arm's radius, metres.
    up : (3,) float
        Unit.
    step : float
        Spacing of the line's samples, metres.

    Returns
    -------
    underarm : (3,) float or None
        A point of ``points``.
    """
    arm = root - elbow
    length = float(np.linalg.norm(arm))
    if length <= 0.0 or radius <= 0.0:
        return None
    along = arm / length
    elevation = float(np.arcsin(np.clip(-(along @ up), -1.0, 1.0)))
    if not UNDERSIDE_ELEVATION[0] <= elevation <= UNDERSIDE_ELEVATION[1]:
        return None
    down = -up + along * float(up @ along)
    down /= np.linalg.norm(down)
    t = np.arange(0.0, UNDERSIDE_ENTRY[1], step / length)
    gap, _ = tree.query(elbow + t[:, None] * arm + (1.0 + UNDERSIDE_GAP) * radius * down)
    clear = gap > 0.5 * UNDERSIDE_GAP * radius
    if not clear[t < UNDERSIDE_ENTRY[0]].any():
        return None
    first_clear = int(np.argmax(clear))
    met = np.flatnonzero(~clear[first_clear:])
    if not len(met) or t[first_clear + met[0]] < UNDERSIDE_ENTRY[0]:
        return None
    corner = elbow + t[first_clear + met[0]] * arm + radius * down
    halfway = down - along  # the wall faces back along the arm
    halfway /= np.linalg.norm(halfway)
    near = np.asarray(tree.query_ball_point(corner, UNDERSIDE_CREASE_REACH * radius), dtype=int)
    near = near[(points[near] - elbow) @ down > 0.0]
    if not len(near):
        return points[int(tree.query(corner)[1])]
    _, hood = tree.query(points[near], k=min(NORMAL_NEIGHBOURS, len(points)))
    normals, _ = pca_normals(points[hood])
    return points[near[np.argmax(np.abs(normals @ halfway))]]


#: steps a tip climbs at most towards the far end of its protrusion
TIP_CLIMB_ROUNDS = 4


def refine_tips(
    graph: sparse.csr_matrix,
    tips: np.ndarray,
    tip_distances: np.ndarray,
    radius: float = 0.25,
    max_move: np.ndarray | None = None,
    max_rounds: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Move each tip to the extremity proper: the point of its neighbourhood farthest from the body.

    A protrusion's HKS maximum can sit on its side (the heel, the back of the
    hand); SPEC's hand and foot are the far tip (middle finger, longest toe).
    "Far" is measured from the body's geodesic centre, the node whose summed
    distance to all tips is smallest. The tip climbs: it moves to the farthest
    point within ``radius`` of where it stands, and again from there, until
    it stays put (a crouching foot's HKS maximum can sit on the heel, more
    than one radius from the toes).

    Parameters
    ----------
    graph : (w, w) sparse matrix
    tips : (t,) int
    tip_distances : (t, w) float
        Geodesic distances from each tip on ``graph`` (given back as they are
        when no tip moves).
    radius : float
        Metres around each tip searched in one step.
    max_move : (t,) float, optional
        Metres a tip may move at most from where it started; a step to a
        point farther away is not taken. A hand resting on the hip is nearer
        the body's centre than its own forearm (the contact is a shortcut),
        so its farthest point runs up the forearm to the edge of the search.
    max_rounds : int, optional
        Steps at most (default ``TIP_CLIMB_ROUNDS``).

    Returns
    -------
    tips : (t,) int
        Refined tips.
    distances : (t, w) float
        Geodesic distances from the refined tips.
    """
    total = np.where(np.isfinite(tip_distances), tip_distances, np.nan).sum(axis=0)
    total[~np.all(np.isfinite(tip_distances), axis=0)] = np.inf
    centre = int(np.argmin(total))
    from_centre = csgraph.dijkstra(graph, directed=False, indices=centre)
    from_centre = np.where(np.isfinite(from_centre), from_centre, -np.inf)
    limit = np.full(len(tips), np.inf) if max_move is None else np.asarray(max_move)
    refined = np.asarray(tips, dtype=np.int64).copy()
    current = np.asarray(tip_distances)
    for _ in range(TIP_CLIMB_ROUNDS if max_rounds is None else max_rounds):
        moved = False
        for t in range(len(refined)):
            near = np.flatnonzero(current[t] < radius)
            if not len(near):
                continue
            best = int(near[np.argmax(from_centre[near])])
            if from_centre[best] > from_centre[refined[t]] and tip_distances[t][best] <= limit[t]:
                refined[t] = best
                moved = True
        if not moved:
            break
        current = csgraph.dijkstra(graph, directed=False, indices=refined)
    return refined, current


def tip_thickness(
    points: np.ndarray, tip_distances: np.ndarray, lo: float = 0.06, hi: float = 0.14
) -> np.ndarray:
    """Median ring radius of each tip's protrusion between ``lo`` and ``hi`` metres from it.

    A head is about 8 cm in radius there, a hand or foot 2-5 cm.

    Returns
    -------
    thickness : (t,) float
    """
    out = []
    for d in tip_distances:
        rings = level_set_rings(points, d, RING_STEP, hi)
        sel = rings.distance >= lo
        out.append(float(np.nanmedian(rings.radii[sel])) if np.any(rings.counts[sel]) else 0.0)
    return np.asarray(out)


def limb_profile(
    points: np.ndarray,
    distance: np.ndarray,
    tip: int,
    kind: str,
    min_root_distance: float | None = None,
    joint_distance: float | None = None,
) -> LimbProfile:
    """Root and joint of one limb from the rings around its tip.

    Parameters
    ----------
    points : (w, 3) float
        Working points, metres.
    distance : (w,) float
        Geodesic distance from ``tip``.
    tip : int
    kind : {"arm", "leg"}
    min_root_distance : float, optional
        Metres from the tip before which no root is searched; defaults to
        ``MIN_ROOT_DISTANCE[kind]``.
    joint_distance : float, optional
        Metres from the tip to the joint of a straight limb (no bend found);
        defaults to ``JOINT_SHARE[kind]`` of the tip-to-root distance.

    Returns
    -------
    profile : LimbProfile
    """
    rings = level_set_rings(points, distance, RING_STEP, MAX_LIMB_LENGTH[kind])
    if min_root_distance is None:
        min_root_distance = MIN_ROOT_DISTANCE[kind]
    start = int(min_root_distance / RING_STEP)
    onset = spreading_onset(rings.radii, RING_STEP, start, relapse=RELAPSE)
    if onset is None:  # no clear torso: take the ring where the radius grows most
        grow = np.diff(np.nan_to_num(rings.radii, nan=0.0))
        onset = (
            int(start + np.argmax(grow[start:]) + 1) if len(grow) > start else len(rings.radii) - 1
        )
    limb_radius = float(np.nanmedian(rings.radii[1:onset])) if onset > 1 else RING_STEP
    # the spreading shows about one limb radius past the junction
    back = int(round(ROOT_BACKOFF[kind] * limb_radius / RING_STEP))
    root = int(np.clip(onset - back, 1, len(rings.radii) - 1))
    extend = int(round(BOUND_EXTEND[kind] * limb_radius / RING_STEP))
    bound = int(np.clip(onset + extend, 1, len(rings.radii) - 1))
    far = min(onset + 5, len(rings.radii) - 1)
    root_jump = float(rings.radii[far] / limb_radius) if limb_radius > 0 else 1.0
    root_distance = float(rings.distance[root])
    span_rings = int(round(ROOT_RADIUS_SPAN / RING_STEP))
    # the joint: a clear bend of the axis, else the anthropometric share
    lo, hi = joint_search_window(root, kind)
    span = max(2, int(0.08 / RING_STEP))
    angles = bend_angles(rings.centres[: root + 1], span)
    window = angles[lo : hi + 1] if hi > lo else np.array([])
    threshold = LEG_BEND_THRESHOLD if kind == "leg" else BEND_THRESHOLD
    from_bend = bool(len(window) and np.nanmax(np.nan_to_num(window, nan=0.0)) > threshold)
    if from_bend:
        joint_ring = lo + int(np.nanargmax(np.nan_to_num(window, nan=-1.0)))
    else:
        if joint_distance is None:
            joint_distance = JOINT_SHARE[kind] * root_distance
        joint_ring = int(round(joint_distance / RING_STEP))
    joint_ring = int(np.clip(joint_ring, 1, root))
    joint = _ring_centre(rings, joint_ring)
    return LimbProfile(
        tip=int(tip),
        root_ring=rings.members(root),
        bound_ring=rings.members(bound),
        root_distance=root_distance,
        root_centre=_ring_centre(rings, root),
        root_radius=float(np.nanmedian(rings.radii[max(1, root - span_rings) : root + 1])),
        joint=joint,
        joint_from_bend=from_bend,
        root_jump=root_jump,
        rings=rings,
    )


#: an HKS candidate is a bent knee's kneecap if it lies this far from the
#: toes along the leg (metres, past the heel; at most this share of the way
#: to the crotch, short of the hip), this high above the toes (metres), and
#: within this many ring radii of the axis of the toes' ring through it
KNEECAP_REACH = (0.45, 0.8)
KNEECAP_RISE = 0.15
KNEECAP_RING = 2.0


def kneecap_knee(
    points: np.ndarray,
    profile: LimbProfile,
    distance: np.ndarray,
    other_distance: np.ndarray,
    crotch_distance: float,
    candidates: np.ndarray,
    up: np.ndarray,
) -> np.ndarray | None:
    """The knee of a bent leg from the HKS candidate on its kneecap, if there is one.

    A bent knee protrudes, and HKS finds it: every squatting and sitting knee
    of the development sets has a candidate 5-7 cm from the joint. The rings
    of a leg folded calf on thigh spill at the contact, and their bends miss
    the knee by 6-14 cm. The knee is the candidate taken one ring radius
    into the leg.

    Parameters
    ----------
    points : (w, 3) float
    profile : LimbProfile
        The leg's, from its toes; legs without a bend (``joint_from_bend``)
        keep their knee.
    distance, other_distance : (w,) float
        Geodesic distances from this leg's toes and from the other leg's.
    crotch_distance : float
        Geodesic metres from this leg's toes to the crotch.
    candidates : (c,) int
        HKS candidates that are none of the five tips.
    up : (3,) float

    Returns
    -------
    knee : (3,) float or None
        ``None`` when no candidate lies on the knee (the nearest to the bend's
        joint is taken when several do).
    """
    candidates = np.asarray(candidates, dtype=np.int64)
    if not profile.joint_from_bend or not len(candidates):
        return None
    lo, share = KNEECAP_REACH
    d = distance[candidates]
    on_leg = (d >= lo) & (d <= share * crotch_distance) & (d < other_distance[candidates])
    on_leg &= (points[candidates] - points[profile.tip]) @ up >= KNEECAP_RISE
    rings = profile.rings
    ring = np.clip(
        np.floor(np.nan_to_num(d, posinf=0.0) / RING_STEP).astype(int), 0, len(rings.distance) - 1
    )
    off_axis = np.linalg.norm(points[candidates] - rings.centres[ring], axis=1)
    on_leg &= np.nan_to_num(off_axis, nan=np.inf) <= KNEECAP_RING * np.nan_to_num(
        rings.radii[ring], nan=0.0
    )
    if not on_leg.any():
        return None
    chosen = np.flatnonzero(on_leg)
    best = chosen[np.argmin(np.linalg.norm(points[candidates[chosen]] - profile.joint, axis=1))]
    cap = points[candidates[best]]
    radius = float(np.nanmedian(rings.radii[max(1, ring[best] - 3) : ring[best] + 4]))
    inward = points[np.linalg.norm(points - cap, axis=1) < 1.5 * radius].mean(axis=0) - cap
    return cap + radius * inward / max(float(np.linalg.norm(inward)), 1e-12)


def joint_search_window(root: int, kind: str) -> tuple[int, int]:
    """First and last ring searched for a limb's joint bend.

    ``BEND_WINDOW`` of the tip-to-root rings, but never nearer the tip than
    ``MIN_BEND_DISTANCE``: seen from the toes, the ankle bends too, and a
    folded leg whose root ring came early would bring it into the window.

    Parameters
    ----------
    root : int
        Index of the limb's root ring (rings ``RING_STEP`` apart from the tip).
    kind : {"arm", "leg"}

    Returns
    -------
    lo, hi : int
        Ring indices, inclusive; ``hi <= lo`` leaves nothing to search.
    """
    lo, hi = (int(share * root) for share in BEND_WINDOW[kind])
    return max(lo, int(round(MIN_BEND_DISTANCE[kind] / RING_STEP))), hi


def arm_joint(profile: LimbProfile, along: float, reach: float) -> tuple[np.ndarray, bool]:
    """The elbow of an arm from its hand's rings: a bend a forearm away, else a length.

    A hand resting on the thigh spills its rings there, and their centres
    swing over and back: a "bend" at the wrist. The elbow lies about a
    forearm's length from the hand, so a bend nearer than
    ``MIN_BEND_REACH`` forearms is no elbow.

    Without a bend, the elbow is the ring the longer of two lengths from
    the hand: the forearm's ``reach``, and ``JOINT_SHARE`` of the
    tip-to-root length. Each errs short in its own way: the root comes
    early where the rings meet the torso's side (an arm held down at an
    angle, a hand on the body), the torso, which ``reach`` is scaled by,
    is shorter in a crouch.

    Parameters
    ----------
    profile : LimbProfile
        The arm's, from its hand.
    along : float
        Geodesic metres from the hand's tip to ``profile.joint``.
    reach : float
        Tip-to-elbow length expected, metres.

    Returns
    -------
    joint : (3,) float
    from_bend : bool
    """
    if profile.joint_from_bend and along >= MIN_BEND_REACH * reach:
        return profile.joint, True
    length = max(reach, JOINT_SHARE["arm"] * profile.root_distance)
    root = int(np.argmin(np.abs(profile.rings.distance - profile.root_distance)))
    ring = int(np.clip(np.argmin(np.abs(profile.rings.distance - length)), 1, max(1, root)))
    return _ring_centre(profile.rings, ring), False


def _ring_centre(rings: Rings, i: int) -> np.ndarray:
    """Centre of ring ``i``, or of the nearest non-empty ring."""
    valid = np.flatnonzero(rings.counts > 0)
    j = valid[np.argmin(np.abs(valid - i))]
    return rings.centres[j].copy()


def facing_direction(
    points: np.ndarray, feet: list[LimbProfile], up: np.ndarray
) -> tuple[np.ndarray, float]:
    """The direction the person faces, from the feet pointing forward.

    Parameters
    ----------
    points : (w, 3) float
    feet : list of LimbProfile
        The two legs, profiled from the toe tips.
    up : (3,) float
        Unit up vector.

    Returns
    -------
    front : (3,) float
        Horizontal unit vector.
    confidence : float
        In [0, 1]: agreement and length of the two feet's cues.
    """
    cues = []
    for leg in feet:
        rings = leg.rings
        # the ankle region: rings 0.16-0.26 m from the toe tip
        sel = [
            i
            for i in range(len(rings.distance))
            if 0.16 <= rings.distance[i] <= 0.26 and rings.counts[i]
        ]
        if not sel:
            continue
        ankle = np.nanmean(rings.centres[sel], axis=0)
        v = points[leg.tip] - ankle
        v -= (v @ up) * up
        cues.append(v)
    if not cues:
        return np.array([1.0, 0.0, 0.0]), 0.0
    total = np.sum(cues, axis=0)
    norm = np.linalg.norm(total)
    if norm == 0:
        return np.array([1.0, 0.0, 0.0]), 0.0
    front = total / norm
    agreement = 1.0
    if len(cues) == 2:
        a, b = (c / max(np.linalg.norm(c), 1e-9) for c in cues)
        agreement = float(np.clip(a @ b, 0.0, 1.0))
    length = float(np.clip(np.mean([np.linalg.norm(c) for c in cues]) / 0.08, 0.0, 1.0))
    return front, agreement * length


def perineum_node(
    points: np.ndarray,
    d_left: np.ndarray,
    d_right: np.ndarray,
    root_left: float,
    root_right: float,
    up: np.ndarray,
    tolerance: float = 0.03,
    hips: tuple | None = None,
    d_head: np.ndarray | None = None,
    floors: tuple[float, float] | None = None,
) -> int:
    """The crotch: where the two feet's wavefronts meet, at its lowest.

    Among the torso points equally far from both feet, those on a nearly
    shortest foot-to-foot path (within ``PERINEUM_SLACK`` of it) are the
    crotch's; the lowest of them is the perineum. The lowest equidistant
    point alone can be a hand hanging between the legs. With the crown's
    distances, points nearer the crown than ``PERINEUM_HEAD_SHARE`` of the
    toes' distance from it are no crotch.

    Parameters
    ----------
    points : (w, 3) float
    d_left, d_right : (w,) float
        Geodesic distances from the two toe tips.
    root_left, root_right : float
        Tip-to-root distances of the two legs (points nearer belong to the legs).
    up : (3,) float
    tolerance : float
        Metres of |d_left - d_right| still counted as equidistant.
    hips : tuple of two (3,) float, optional
        Centres of the two legs' root rings; the perineum lies between them.
    d_head : (w,) float, optional
        Geodesic distances from the top of the head.
    floors : two floats, optional
        Metres from the left and the right foot within which no point is
        the crotch (the legs' root floors: thighs pressed together join
        below the crotch, and the feet's wavefronts meet there first).

    Returns
    -------
    node : int
    """
    finite = np.isfinite(d_left) & np.isfinite(d_right)
    floor_left, floor_right = floors if floors is not None else (0.0, 0.0)
    torso = (
        finite
        & (d_left >= max(0.9 * root_left, floor_left))
        & (d_right >= max(0.9 * root_right, floor_right))
    )
    if d_head is not None:  # not up at the neck
        toes = 0.5 * (
            d_head[np.argmin(np.where(finite, d_left, np.inf))]
            + d_head[np.argmin(np.where(finite, d_right, np.inf))]
        )
        if np.isfinite(toes):
            torso &= d_head >= PERINEUM_HEAD_SHARE * toes
    if hips is not None:  # between the legs, not out at the side (a hand by the hip)
        left_hip, right_hip = hips
        across = left_hip - right_hip
        across -= (across @ up) * up
        width = np.linalg.norm(across)
        if width > 0:
            lateral = (points - 0.5 * (left_hip + right_hip)) @ (across / width)
            torso &= np.abs(lateral) < 0.5 * width
    gap = np.full(len(points), np.inf)
    gap[finite] = np.abs(d_left[finite] - d_right[finite])
    mid = torso & (gap < tolerance)
    if not mid.any():
        mid = torso if torso.any() else finite
    idx = np.flatnonzero(mid)
    # where the two feet's wavefronts meet first, not a hand hanging lower
    reach = d_left[idx] + d_right[idx]
    idx = idx[reach <= reach.min() + PERINEUM_SLACK]
    height = points[idx] @ up
    return int(idx[np.argmin(height)])


#: metres from the top of the head within which its widest ring lies (the
#: head, crown to chin, is about 0.13 of stature, 0.25 m at 1.9 m, and is
#: widest above the chin)
HEAD_WIDEST_REACH = 0.25


def neck_centre(points: np.ndarray, d_head: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Centre of the cross-section at the base of the neck, from the head's rings.

    Down from the top of the head the rings widen over the skull, narrow to
    the neck and widen at the shoulders; the neck is the narrowest ring below
    the head's widest (within ``HEAD_WIDEST_REACH`` of the top), and the neck
    base the ring where they start spreading (the radius growing by 0.3 per
    unit distance, as for a limb root), or the last ring before they are 1.5
    times as wide as the neck, whichever comes first.

    Returns
    -------
    centre : (3,) float
    ring : (r,) int
        Nodes of the neck-base ring.
    confidence : float
    """
    rings = level_set_rings(points, d_head, RING_STEP, 0.6)
    radii = rings.radii
    search = np.flatnonzero((rings.distance >= 0.12) & (rings.distance <= 0.40))
    # the neck lies below the head's widest ring: over the skull the rings
    # only widen, and a crown narrower than the neck (or a head top found
    # off the crown, which tilts them) puts rings narrower than it above
    over_head = np.where(rings.distance <= HEAD_WIDEST_REACH, radii, np.nan)
    if np.isfinite(over_head).any():
        below_head = search[search > int(np.nanargmax(over_head))]
        search = below_head if len(below_head) else search
    narrow = int(search[np.nanargmin(radii[search])])
    jump = first_jump(radii, narrow + 1, 1.5, sustain=2)
    if jump is None:
        jump = min(narrow + 3, len(radii) - 1)
    # the base is where the rings start spreading onto the shoulders, which
    # shows before they are half as wide again as the neck
    base = max(jump - 1, narrow)
    onset = spreading_onset(radii, RING_STEP, narrow + 1)
    if onset is not None:
        base = max(min(onset, base), narrow)
    ratio = radii[jump] / radii[narrow] if radii[narrow] > 0 else np.nan
    confidence = float(np.clip(ratio - 1.0, 0.0, 1.0)) if np.isfinite(ratio) else 0.0
    return _ring_centre(rings, base), rings.members(base), confidence


#: angular sectors round the torso axis in which a slab's innermost point is taken
GIRTH_SECTORS = 24

#: rounds that move a slab's centre to the centre of its innermost points
GIRTH_CENTRE_ROUNDS = 2

#: slices whose girth is within this share of the narrowest form the waist's
#: plateau; the waist is its middle slice (the torso narrows into a broad
#: plateau, and the minimum itself wanders along it with the sampling)
WAIST_PLATEAU = 0.01


def _cross_axis_basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (3,) normal to the unit ``axis`` and to each other."""
    u = perpendicular_unit(np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.eye(3)[1], axis)
    return u, np.cross(axis, u)


def _sector(x: np.ndarray, y: np.ndarray, n_sectors: int) -> np.ndarray:
    """Angular sector (0 to ``n_sectors`` - 1) of each point (x, y) round the origin; (m,) int."""
    return ((np.arctan2(y, x) + np.pi) / (2 * np.pi) * n_sectors).astype(np.int64) % n_sectors


def inner_shell_radius(
    slab: np.ndarray,
    axis: np.ndarray,
    start: np.ndarray | None = None,
    n_sectors: int = GIRTH_SECTORS,
) -> tuple[float, np.ndarray]:
    """Mean radius of a slab's innermost shell round the torso axis, and its centre.

    An arm or hand resting on the torso lies outside the torso's own
    surface: in each of ``n_sectors`` angular sectors round ``axis`` only
    the point nearest the centre counts, so what rests on the torso (a hand
    on the hip, a forearm across the belly) adds nothing to the girth. The
    centre starts on the line through ``start`` along ``axis`` (else at the
    slab's mean, which the arms pull their way) and moves,
    ``GIRTH_CENTRE_ROUNDS`` times, to the centre of the circle fitted to the
    innermost points.

    Parameters
    ----------
    slab : (m, 3) float
        Points of one torso slab.
    axis : (3,) float
        Unit torso axis.
    start : (3,) float, optional
        A point on the torso's axis line.
    n_sectors : int

    Returns
    -------
    radius : float
        Mean over the sectors that hold points.
    centre : (3,) float
        At the level of the slab's mean along ``axis``.
    """
    u, v = _cross_axis_basis(axis)
    centre = slab.mean(axis=0)
    if start is not None:
        centre = start + ((centre - start) @ axis) * axis
    for round_ in range(GIRTH_CENTRE_ROUNDS + 1):
        flat = slab - centre
        x, y = flat @ u, flat @ v
        radius = np.hypot(x, y)
        sector = _sector(x, y, n_sectors)
        order = np.lexsort((radius, sector))
        first = order[np.r_[True, sector[order][1:] != sector[order][:-1]]]
        if round_ == GIRTH_CENTRE_ROUNDS or len(first) < 3:
            break
        # the centre of the circle through the innermost points (algebraic
        # least squares): their mean leans to the side nearer the centre,
        # which equal angles sample more densely
        fit = np.column_stack([x[first], y[first], np.ones(len(first))])
        (cx, cy, _), *_ = np.linalg.lstsq(fit, x[first] ** 2 + y[first] ** 2, rcond=None)
        centre = centre + 0.5 * cx * u + 0.5 * cy * v
    return float(radius[first].mean()), centre


#: how far out past its slab's innermost point, in its own sector, a point
#: still lies on the innermost shell by default (share of the perineum-to-neck
#: length, 4 cm or so): the torso's ring beside an arm keeps no more (a
#: forearm joined to it by a hand on the hip stands farther out)
SHELL_MARGIN = 0.08

#: height of the slabs in which :func:`on_inner_shell` takes the innermost
#: points (share of the perineum-to-neck length)
SHELL_SLAB = 0.08


def on_inner_shell(
    points: np.ndarray,
    mask: np.ndarray,
    perineum: np.ndarray,
    neck: np.ndarray,
    margin: float | None = None,
    slab: float | None = None,
    n_sectors: int = GIRTH_SECTORS,
) -> np.ndarray:
    """Which of the ``mask`` points lie on the innermost shell round the torso axis.

    A point is on the shell when it lies no more than ``margin`` farther
    from the axis than the innermost masked point of its slab and sector
    (:func:`inner_shell_excess`). A forearm that the torso's rings took in
    (a hand on the hip joins it to the torso) stands out past the torso's
    own surface.

    Parameters
    ----------
    points, mask, perineum, neck, slab, n_sectors
        As for :func:`inner_shell_excess`.
    margin : float, optional
        Share of the perineum-to-neck length (``SHELL_MARGIN``).

    Returns
    -------
    on_shell : (w,) bool
        False outside ``mask``.
    """
    margin = SHELL_MARGIN if margin is None else margin
    return inner_shell_excess(points, mask, perineum, neck, slab, n_sectors) <= margin


def inner_shell_excess(
    points: np.ndarray,
    mask: np.ndarray,
    perineum: np.ndarray,
    neck: np.ndarray,
    slab: float | None = None,
    n_sectors: int = GIRTH_SECTORS,
) -> np.ndarray:
    """How far each ``mask`` point lies out past the innermost shell round the torso axis.

    The points are cut into slabs along the perineum-to-neck axis and into
    ``n_sectors`` angular sectors round it; a point's excess is its distance
    from the axis less that of the innermost masked point of its slab and
    sector.

    Parameters
    ----------
    points : (w, 3) float
    mask : (w,) bool
        The points considered.
    perineum, neck : (3,) float
    slab : float, optional
        Slab height, share of the perineum-to-neck length (``SHELL_SLAB``).
    n_sectors : int

    Returns
    -------
    excess : (w,) float
        Shares of the perineum-to-neck length; ``inf`` outside ``mask``.
    """
    slab = SHELL_SLAB if slab is None else slab
    axis = neck - perineum
    length = float(np.linalg.norm(axis))
    axis = axis / length
    index = np.flatnonzero(mask)
    out = np.full(len(points), np.inf)
    if not len(index):
        return out
    offset = points[index] - perineum
    along = offset @ axis
    flat = offset - np.outer(along, axis)
    u, v = _cross_axis_basis(axis)
    radius = np.linalg.norm(flat, axis=1)
    sector = _sector(flat @ u, flat @ v, n_sectors)
    cell = np.floor(along / (slab * length)).astype(np.int64) * n_sectors + sector
    _, inverse = np.unique(cell, return_inverse=True)
    innermost = np.full(inverse.max() + 1, np.inf)
    np.minimum.at(innermost, inverse, radius)
    out[index] = (radius - innermost[inverse]) / length
    return out


def waist_centre(
    points: np.ndarray,
    torso: np.ndarray,
    perineum: np.ndarray,
    neck: np.ndarray,
    lo: float = 0.28,
    hi: float = 0.6,
    n_slices: int = 17,
    half_thickness: float = 0.04,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Centre of the narrowest torso slice between perineum and neck.

    Each slice's girth is the mean radius of its innermost shell
    (:func:`inner_shell_radius`: a hand on the hip or a forearm across the
    belly that the peeling left on the torso does not widen it), over a
    slab of ``2 * half_thickness`` of the axis, several point spacings
    thick: a working set of about 6,000 points holds some 30 in a slab one
    slice step thick, too few for a girth (a single slice could dip 10-30%
    below its neighbours and take the waist 0.1-0.17 of the axis away).
    The waist is the middle of the slices within ``WAIST_PLATEAU`` of the
    narrowest.

    Parameters
    ----------
    points : (w, 3) float
    torso : (w,) bool
        Torso points (limbs already peeled).
    perineum, neck : (3,) float
    lo, hi : float
        Searched share of the perineum-to-neck axis.
    n_slices : int
    half_thickness : float
        Half the girth's slab, as a share of the perineum-to-neck axis.

    Returns
    -------
    centre : (3,) float
    ring : (r,) int
        Indices into ``points`` of the waist slice (where part 9 meets 10).
    confidence : float
        How much narrower the waist is than the widest searched slice.
    """
    axis = neck - perineum
    length = np.linalg.norm(axis)
    axis = axis / length
    index = np.flatnonzero(torso)
    t = (points[index] - perineum) @ axis / length
    pts = points[index]
    step = (hi - lo) / (n_slices - 1)
    levels = np.linspace(lo, hi, n_slices)
    radii = np.full(n_slices, np.nan)
    centres = np.zeros((n_slices, 3))
    for i, s in enumerate(levels):
        sel = np.abs(t - s) < half_thickness
        if sel.sum() < 10:
            continue
        radii[i], centres[i] = inner_shell_radius(pts[sel], axis, perineum + s * length * axis)
    if np.all(np.isnan(radii)):
        return perineum + 0.37 * (neck - perineum), np.empty(0, dtype=np.int64), 0.0
    narrowest = float(np.nanmin(radii))
    # the torso narrows into a plateau: its middle, not the noisy minimum
    plateau = np.flatnonzero(radii <= (1.0 + WAIST_PLATEAU) * narrowest)
    chosen = int(plateau[np.argmin(np.abs(levels[plateau] - levels[plateau].mean()))])
    # the section itself, where part 9 meets part 10, is one step thick
    ring = index[np.abs(t - levels[chosen]) < 0.5 * step]
    confidence = float(np.clip((np.nanmax(radii) / narrowest - 1.0) / 0.2, 0.0, 1.0))
    return centres[chosen], ring, confidence


def choose_body_tips(
    points: np.ndarray,
    graph: sparse.csr_matrix,
    candidates: np.ndarray,
    persistence: np.ndarray,
    up: np.ndarray,
    min_separation: float = 0.35,
    max_hand_thickness: float = HAND_MAX_THICKNESS,
    distances: np.ndarray | None = None,
) -> tuple[dict[str, object], np.ndarray, np.ndarray, float]:
    """Pick and name the five tips (head, hands, feet) among HKS candidates.

    HKS finds the hands even where they touch the body (the paper's point),
    but geodesic distances across a contact lie, so the choice leans on
    what contacts do not change:

    - the feet are the two lowest candidates (mutually apart);
    - the head is the highest candidate found at half the diffusion times or
      more, unless a much thinner one rises above it (a raised hand): then
      it is the thickest of those found at ``HEAD_PERSISTENCE`` of the
      times or more (a heavy body's seat, found at fewer, can be thicker
      than the head);
    - the hands are the two candidates farthest from the head (mutually
      apart, and at least two foot lengths from either foot), those found at
      the most diffusion times first (``HAND_TIERS``): a hand lies beyond
      its own elbow from the head, whatever it rests on, so a candidate
      within ``HAND_MIN_REACH`` of the way from the head to the feet (a
      shoulder) is none, nor one on the way from the head to a farther
      one. Candidates nearly as thick as the head (``max_hand_thickness``)
      are no hands while two others are left: the buttock of a squat, the
      crotch of a seated person. Nor are bends (``bent_tip``: an elbow held
      out, whose hand rests on the hip), while two hands apart are left
      without them.

    Parameters
    ----------
    points : (w, 3) float
    graph : (w, w) sparse matrix
    candidates : (c,) int
        HKS candidates (working-point indices).
    persistence : (c,) float
        Share of the diffusion times at which each candidate was found.
    up : (3,) float
    min_separation : float
        Metres (geodesic) between two tips.
    max_hand_thickness : float
        Share of the head's thickness (``tip_thickness``) from which a
        candidate is no hand; ``inf`` turns the rule off.
    distances : (c, w) float, optional
        Geodesic distances from each candidate, if already computed.

    Returns
    -------
    roles : dict
        ``{"head": i, "hands": (i, j), "feet": (k, l)}``, indices into ``tips``.
    tips : (5,) int
        Working-point indices (head, two hands, two feet).
    distances : (5, w) float
        Geodesic distances from each tip.
    confidence : float
    """
    cand = np.asarray(candidates, dtype=np.int64)
    d = csgraph.dijkstra(graph, directed=False, indices=cand) if distances is None else distances
    pair = d[:, cand]
    height = points[cand] @ up
    apart = lambda i, chosen: all(pair[i, j] >= min_separation for j in chosen)  # noqa: E731
    feet: list[int] = []
    for i in np.argsort(height):
        if apart(i, feet):
            feet.append(int(i))
        if len(feet) == 2:
            break
    rest = [i for i in range(len(cand)) if i not in feet and apart(i, feet)]
    # a hand is never a foot's own toe or heel: at least two foot lengths away
    handy = [i for i in rest if np.min(pair[i, feet]) >= FOOT_CLEARANCE]
    strong = [i for i in rest if persistence[i] >= 0.5] or rest
    if len(feet) < 2 or len(strong) == 0:
        raise ValueError("fewer than five separate tips among the candidates")
    thickness = tip_thickness(points, d)
    thick = thickness[strong]
    # a raised hand rises above the head and is much thinner; the head is
    # then the thickest of those found at most diffusion times (a heavy
    # body's seat, found at fewer, can be thicker than the head)
    highest = int(np.argmax(height[strong]))
    lasting = persistence[strong] >= HEAD_PERSISTENCE
    thickest = int(np.argmax(np.where(lasting, thick, -np.inf) if lasting.any() else thick))
    head = strong[thickest] if thick[highest] < 0.6 * thick[thickest] else strong[highest]
    from_head = np.where(np.isfinite(pair[head]), pair[head], -1.0)
    # a hand lies beyond its elbow: a candidate nearer the head is a
    # shoulder or the chest (while two hands apart are left)
    far = [i for i in handy if from_head[i] >= HAND_MIN_REACH * np.mean(from_head[feet])]
    if any(apart(i, [j, head]) and apart(j, [head]) for i in far for j in far if i != j):
        handy = far
    # a bulge of the body (buttock, crotch, shoulder) is as thick as the
    # head; a hand is thinner, even pressed on the hip
    slim = [i for i in handy if thickness[i] < max_hand_thickness * thickness[head]]
    if len([i for i in slim if i != head]) >= 2:
        handy = slim
    # a hand lies beyond its own elbow from the head: a candidate on the way
    # to a farther one is no hand (while two others are left)
    ends = [i for i in handy if not any(_on_the_way(from_head, pair, i, j) for j in handy)]
    if len([i for i in ends if i != head]) >= 2:
        handy = ends
    bent: dict[int, bool] = {}  # tested only on the candidates about to be taken, once each

    def is_bent(i: int) -> bool:
        if i not in bent:
            bent[i] = bent_tip(graph, d[i], d[head])
        return bent[i]

    def pick(skip_bends: bool) -> list[int]:
        hands: list[int] = []
        for threshold in HAND_TIERS:
            pool = [
                i for i in handy if i != head and persistence[i] >= threshold and i not in hands
            ]
            for i in sorted(pool, key=lambda i: -from_head[i]):
                if len(hands) == 2 or not apart(i, hands + [head]):
                    continue
                if skip_bends and is_bent(i):
                    continue
                hands.append(i)
        return hands

    hands = pick(skip_bends=True)
    if len(hands) < 2:
        hands = pick(skip_bends=False)
    if len(hands) < 2:
        raise ValueError("fewer than five separate tips among the candidates")
    chosen = [head, *hands, *feet]
    others = [thick[k] for k in range(len(strong)) if strong[k] != head]
    head_thick = thick[strong.index(head)]
    margin = (head_thick - max(others)) / head_thick if others and head_thick > 0 else 1.0
    gap = (np.sort(height[[head, *hands]])[0] - max(height[feet])) / max(np.ptp(height), 1e-9)
    confidence = float(np.clip(min(margin / 0.3, gap / 0.2), 0.0, 1.0))
    roles = {"head": 0, "hands": (1, 2), "feet": (3, 4)}
    return roles, cand[chosen], d[chosen], confidence


def bent_tip(
    graph: sparse.csr_matrix, distance: np.ndarray, d_head: np.ndarray, min_nodes: int = 5
) -> bool:
    """Whether a tip's rings part into two tubes: the bend of a limb, not its end (``BENT_TIP``).

    Parameters
    ----------
    graph : (w, w) sparse matrix
    distance : (w,) float
        Geodesic distance from the tip.
    d_head : (w,) float
        Geodesic distance from the head.
    min_nodes : int
        Smaller pieces of a ring are ignored.

    Returns
    -------
    bent : bool
    """

    def pieces(at: float) -> list[np.ndarray]:
        band = np.flatnonzero(np.abs(distance - at) < RING_STEP)
        if len(band) < min_nodes:
            return []
        return [nodes for nodes in _band_pieces(graph, band) if len(nodes) >= min_nodes]

    tip_from_head = d_head[int(np.argmin(distance))]
    lo, hi = BENT_TIP["cap"]
    cap = np.median([sum(map(len, pieces(at))) for at in np.arange(lo, hi + 1e-9, RING_STEP)])
    run = 0
    lo, hi = BENT_TIP["rings"]
    for at in np.arange(lo, hi + 1e-9, RING_STEP):
        ring = pieces(at)
        two_tubes = (
            len(ring) >= 2
            and len(ring[1]) >= BENT_TIP["pieces"] * len(ring[0])
            and len(ring[0]) <= BENT_TIP["growth"] * cap
            and min(tip_from_head - np.median(d_head[nodes]) for nodes in ring[:2])
            < BENT_TIP["toward"] * at
        )
        run = run + 1 if two_tubes else 0
        if run >= BENT_TIP["run"]:
            return True
    return False


def _on_the_way(from_head: np.ndarray, pair: np.ndarray, i: int, j: int) -> bool:
    """Whether candidate ``i`` lies on a shortest path from the head to candidate ``j``.

    ``from_head`` (c,) and ``pair`` (c, c) are geodesic distances from the
    head and between candidates (``HAND_ON_THE_WAY``).
    """
    return bool(
        from_head[j] > from_head[i] + HAND_ON_THE_WAY["beyond"]
        and from_head[i] + pair[i, j] <= from_head[j] * (1.0 + HAND_ON_THE_WAY["slack"])
    )


def head_over_feet(points: np.ndarray, head: int, feet: np.ndarray, up: np.ndarray) -> float:
    """How upright the body stands: cosine between ``up`` and feet-to-head.

    Standing, sitting or squatting, the head is above the feet (0.90-1.0
    with the true up axis on 440 synthetic cases). Under a wrong up axis
    the tips chosen as head and feet are whatever lies highest and lowest
    along it, and the line between them leans.

    Parameters
    ----------
    points : (w, 3) float
    head : int
        Index of the head's tip.
    feet : (2,) int
        Indices of the feet's tips.
    up : (3,) float
        Unit up vector.

    Returns
    -------
    cosine : float
        In [-1, 1]; 1 when the head is straight above the feet's midpoint.
    """
    rise = points[head] - points[np.asarray(feet)].mean(axis=0)
    length = float(np.linalg.norm(rise))
    return float(rise @ up / length) if length > 0 else 0.0


def arm_branches(
    points: np.ndarray,
    graph: sparse.csr_matrix,
    d_head: np.ndarray,
    neck: np.ndarray,
    neck_distance: float,
    left: np.ndarray,
    up: np.ndarray,
    step: float = RING_STEP,
    width: float = 2 * RING_STEP,
    depth: float = 0.8,
    min_nodes: int = 5,
    restart_short: bool = False,
) -> tuple[np.ndarray, np.ndarray, dict[int, int], dict[int, np.ndarray]]:
    """The arms as branches of the head's wavefront: +1 left, -1 right, 0 elsewhere.

    Down from the neck the head's level sets are one ring round the
    shoulders; below the armpits each free upper arm is a ring of its own
    beside the torso's, and stays one down the arm until it rests on the body
    or ends. Seen from the head, a hand on the hip cannot shorten the arm:
    these rings find the upper arm where the rings from the hand spill onto
    the torso at the contact.

    Parameters
    ----------
    points : (w, 3) float
    graph : (w, w) sparse matrix
    d_head : (w,) float
        Geodesic distance from the top of the head.
    neck : (3,) float
        Neck base centre.
    neck_distance : float
        ``d_head`` at the neck base.
    left, up : (3,) float
        The person's left and up (unit).
    step, width : float
        Bands of ``d_head`` ``width`` wide, every ``step``, from 2 steps below
        the neck base to ``depth`` below it.
    min_nodes : int
        Smaller pieces of a band are ignored.
    restart_short : bool
        A branch lost within ``MIN_BRANCH_BANDS`` bands of its start is
        forgotten (its nodes, armpit, axis and torso rings) and sought
        again below. The band just below the neck can fall into two halves
        of like size at the shoulders, and the half that is not the
        torso's starts a branch that ends two bands on, before the arm.

    Returns
    -------
    side : (w,) int
    torso : (w,) bool
        The torso's ring of every band where an arm branch was found: not
        arm, whatever the hand's rings say.
    armpits : dict
        Side -> node: where each branch starts, the torso's node nearest
        to it (the underarm, or the bottom of an arm's contact with the
        torso).
    axes : dict
        Side -> (b, 3) float: the centre of the branch's piece in each band
        it was found in, from the armpit down: the arm's axis as the head's
        wavefront sees it.
    """
    out = np.zeros(len(points), dtype=np.int64)
    last: dict[int, np.ndarray | None] = {1: None, -1: None}
    misses = {1: 0, -1: 0}
    ended = {1: False, -1: False}
    armpits: dict[int, int] = {}
    axes: dict[int, list] = {1: [], -1: []}
    # each branch's own nodes and the torso's rings beside it, band by band
    taken: dict[int, list] = {1: [], -1: []}
    beside: dict[int, list] = {1: [], -1: []}
    for lo in np.arange(neck_distance + 2 * step, neck_distance + depth, step):
        band = np.flatnonzero((d_head >= lo) & (d_head < lo + width))
        if len(band) < 2 * min_nodes:
            continue
        torso_nodes, *others = _band_pieces(graph, band)
        flat = points[torso_nodes] - points[torso_nodes].mean(axis=0)
        flat -= np.outer(flat @ up, up)
        half = float(np.percentile(np.abs(flat @ left), 90))
        # the other pieces big enough to be an arm's ring: nodes, sideways offset
        pieces = dict(enumerate(nodes for nodes in others if len(nodes) >= min_nodes))
        offset = {k: (points[nodes].mean(axis=0) - neck) @ left for k, nodes in pieces.items()}
        for side in (1, -1):
            if ended[side]:
                continue
            if last[side] is None:  # the branch starts beside the torso, on its side
                lateral = [k for k in pieces if side * offset[k] > 0.5 * half]
            else:  # and goes on where it was (the bands overlap)
                lateral = [k for k, nodes in pieces.items() if np.isin(nodes, last[side]).any()]
            if not lateral:
                if last[side] is not None:
                    misses[side] += 1
                    ended[side] = misses[side] >= 2
                    if ended[side] and restart_short and len(axes[side]) < MIN_BRANCH_BANDS:
                        for nodes in taken[side]:
                            out[nodes] = 0
                        taken[side], beside[side], axes[side] = [], [], []
                        armpits.pop(side, None)
                        last[side], misses[side], ended[side] = None, 0, False
                continue
            nodes = pieces[min(lateral)]  # the largest (pieces come largest first)
            if last[side] is None:  # the armpit: the torso's node nearest the new branch
                gap = cKDTree(points[nodes]).query(points[torso_nodes])[0]
                armpits[side] = int(torso_nodes[np.argmin(gap)])
            fresh = nodes[out[nodes] == 0]
            out[fresh] = side
            taken[side].append(fresh)
            last[side], misses[side] = nodes, 0
            beside[side].append(torso_nodes)
            axes[side].append(points[nodes].mean(axis=0))
    torso_beside = np.zeros(len(points), dtype=bool)
    for rings in beside.values():
        for nodes in rings:
            torso_beside[nodes] = True
    axes_out = {side: np.asarray(centres).reshape(-1, 3) for side, centres in axes.items()}
    return out, torso_beside & (out == 0), armpits, axes_out


def _band_pieces(graph: sparse.csr_matrix, band: np.ndarray) -> list[np.ndarray]:
    """The connected pieces of the subgraph on ``band`` (node indices), largest first."""
    rank = largest_components(graph[band][:, band], min_share=0.0)
    return [band[rank == k] for k in range(int(rank.max()) + 1)]


def _ring_piece_centres(
    points: np.ndarray,
    graph: sparse.csr_matrix,
    distance: np.ndarray,
    at: float,
    width: float = 2 * RING_STEP,
    min_nodes: int = 5,
) -> np.ndarray:
    """Centres of the pieces of the ring ``at`` metres of ``distance`` away, largest first.

    Returns
    -------
    centres : (p, 3) float
        One per piece of ``min_nodes`` nodes or more (none when the ring is smaller).
    """
    band = np.flatnonzero(np.abs(distance - at) < 0.5 * width)
    if len(band) < min_nodes:
        return np.empty((0, 3))
    pieces = [nodes for nodes in _band_pieces(graph, band) if len(nodes) >= min_nodes]
    return np.array([points[nodes].mean(axis=0) for nodes in pieces]).reshape(-1, 3)


def elbow_at_reach(
    points: np.ndarray,
    graph: sparse.csr_matrix,
    d_hand: np.ndarray,
    reach: float,
    underarm: np.ndarray,
    width: float = 2 * RING_STEP,
    min_nodes: int = 5,
) -> np.ndarray | None:
    """The elbow as the hand's ring ``reach`` away, on the piece nearest the underarm.

    A hand resting on the body spills its rings onto whatever it touches,
    so they no longer show where the arm meets the torso; the forearm's own
    ring at the forearm's length is still there, beside the pieces that
    spilled (the other hand, a thigh), and nearest the arm's own underarm.

    Parameters
    ----------
    points : (w, 3) float
    graph : (w, w) sparse matrix
    d_hand : (w,) float
        Geodesic distance from the hand's tip.
    reach : float
        Tip-to-elbow length, metres.
    underarm : (3,) float
    width : float
        Ring width, metres.
    min_nodes : int
        Smaller pieces of the ring are ignored.

    Returns
    -------
    elbow : (3,) float or None
        Centre of that piece of the ring; None when the ring is empty.
    """
    centres = _ring_piece_centres(points, graph, d_hand, reach, width, min_nodes)
    if not len(centres):
        return None
    return centres[int(np.argmin(np.linalg.norm(centres - underarm, axis=1)))]


def forearm_side(
    points: np.ndarray,
    graph: sparse.csr_matrix,
    d_hand: np.ndarray,
    tip: int,
    reach: float,
    neck: np.ndarray,
    left: np.ndarray,
    width: float = 2 * RING_STEP,
    min_nodes: int = 5,
) -> int:
    """The side of the body the hand's forearm runs to: +1 left, -1 right, 0 unknown.

    The forearm runs nearly straight from the hand to the elbow, so of the
    hand's ring ``reach`` away, the forearm's piece lies farthest from the
    tip; pieces that spilled across a contact (the other arm, the hip)
    turned back on the way. With the arms crossed, each hand lies on the
    other arm's side and its rings spill onto that arm's root: the elbow's
    side still names the arm.

    Parameters
    ----------
    points : (w, 3) float
    graph : (w, w) sparse matrix
    d_hand : (w,) float
        Geodesic distance from the hand's tip.
    tip : int
        The hand's tip node.
    reach : float
        Tip-to-elbow length, metres.
    neck, left : (3,) float
        Neck base centre; the person's left (unit).
    width : float
        Ring width, metres.
    min_nodes : int
        Smaller pieces of the ring are ignored.

    Returns
    -------
    side : int
        Sign of the farthest piece's centre along ``left`` from the neck (0
        when the ring is empty).
    """
    centres = _ring_piece_centres(points, graph, d_hand, reach, width, min_nodes)
    if not len(centres):
        return 0
    farthest = centres[int(np.argmax(np.linalg.norm(centres - points[tip], axis=1)))]
    return int(np.sign((farthest - neck) @ left))


def held_hand_elbow(
    points: np.ndarray,
    d_hand: np.ndarray,
    d_head: np.ndarray,
    tip: int,
    other: int,
    reach: float,
    neck: np.ndarray,
    left: np.ndarray,
    max_gap: float = 0.1,
) -> np.ndarray | None:
    """The elbow that was taken for the other hand, when the hands are held together.

    Held hands touch, so HKS and the tips' minimum separation leave one tip
    for both, and the other "hand" is the next tip farthest from the head:
    the other arm's elbow. Three things tell it from a second hand
    (``HELD_HANDS``): it lies about one forearm from the held hands along
    the body; it is nearer the head than they are; and the held hands lie
    in front of the body's midline while the elbow is out at its side
    (crossed arms rest each hand on the other arm, as far out as the
    elbows; hands on the hips lie as far from the head as each other).

    Parameters
    ----------
    points : (w, 3) float
    d_hand, d_head : (w,) float
        Geodesic distance from the hand's tip and from the top of the head.
    tip, other : int
        The hand's tip (the one farther from the head) and the other hand's.
    reach : float
        Tip-to-elbow length, metres.
    neck, left : (3,) float
        Neck base centre; the person's left (unit).
    max_gap : float
        Metres round the other tip whose points' centre is the elbow (about
        an arm's diameter and a ring's width: the tip lies on the elbow's
        surface, the landmark at the joint inside).

    Returns
    -------
    elbow : (3,) float or None
        The centre of the points round the other tip, or None when the two
        tips look like two hands.
    """
    shortest, longest = HELD_HANDS["apart"]
    if not shortest * reach <= d_hand[other] <= longest * reach:
        return None
    if d_head[tip] - d_head[other] < HELD_HANDS["rise"] * reach:
        return None
    offset = np.abs((points[[tip, other]] - neck) @ left)
    if offset[0] > HELD_HANDS["midline"] * offset[1]:
        return None
    return points[np.linalg.norm(points - points[other], axis=1) <= max_gap].mean(axis=0)


def _within_reach(distance: np.ndarray, reach: float, tolerance: float) -> np.ndarray:
    """Whether each distance (any shape) lies within ``tolerance`` to ``1 / tolerance`` reaches."""
    return (tolerance * reach <= distance) & (distance <= reach / tolerance)


def elbow_on_branch(
    axis: np.ndarray,
    hand_distance: np.ndarray,
    reach: float,
    span: int = 4,
    tolerance: float = 0.6,
) -> np.ndarray | None:
    """The elbow where the head's arm branch bends, or where it ends.

    Seen from the head, the arm's axis runs from the armpit down the upper
    arm and turns at the elbow, whatever the hand rests on; a branch that
    stops short, where the forearm lies on the body, ends at the elbow.

    Parameters
    ----------
    axis : (b, 3) float
        The branch's axis points, from the armpit down (``arm_branches``).
    hand_distance : (b,) float
        Geodesic distance from the hand's tip to each axis point.
    reach : float
        Tip-to-elbow length expected, metres.
    span : int
        Axis points either side over which the bend is measured.
    tolerance : float
        A bend or the branch's end is the elbow only if its distance from the
        hand lies within ``tolerance`` and ``1 / tolerance`` times ``reach``
        (else the branch ran down the whole arm, or stopped at the shoulder).

    Returns
    -------
    elbow : (3,) float or None
        The sharpest bend (turning by more than ``BEND_THRESHOLD``) of the
        axis points whose hand distance lies in that window (where a hand
        rests on a thigh the branch turns onto it at the wrist: no elbow),
        else the plausible end, else None.
    """
    plausible = _within_reach(hand_distance, reach, tolerance)
    if len(axis) > 2 * span:
        angles = np.where(plausible, np.nan_to_num(bend_angles(axis, span), nan=0.0), 0.0)
        if angles.max() > BEND_THRESHOLD:
            return axis[int(np.argmax(angles))].copy()
    if len(axis) >= 3 and plausible[-1]:
        return axis[-1].copy()
    return None


def bent_elbow(
    points: np.ndarray,
    hand_distance: np.ndarray,
    head_distance: np.ndarray,
    hand: int,
    candidates: np.ndarray,
    bent: np.ndarray,
    reach: float,
    tolerance: float = 0.6,
) -> np.ndarray | None:
    """The elbow of a bent arm from the HKS candidate on its point, if one lies a forearm away.

    An elbow held out (a hand on the hip) sticks out, and HKS finds it; its
    rings part into the upper arm and the forearm (``bent_tip``), whatever
    the hand rests on. Of the candidates within 10 cm of the elbows of hands
    on the hips of 770 development scans, 129 of 147 are bent.

    Parameters
    ----------
    points : (w, 3) float
    hand_distance, head_distance : (w,) float
        Geodesic distances from the hand's tip and from the head's.
    hand : int
        The hand's tip (working-point index).
    candidates : (c,) int
        HKS candidates that are none of the five tips.
    bent : (c,) bool
        Whether each candidate is a bend (``bent_tip``).
    reach : float
        Tip-to-elbow length expected, metres.
    tolerance : float
        A candidate is the elbow only if its distance from the hand lies
        within ``tolerance`` and ``1 / tolerance`` times ``reach`` (as for
        ``elbow_on_branch``).

    Returns
    -------
    elbow : (3,) float or None
        The bent candidate in that window, nearer the head than the hand
        (a knee bent beside a hand resting on the thigh is a bend a forearm
        away too), whose distance from the hand is nearest ``reach``; None
        if there is none.
    """
    candidates = np.asarray(candidates, dtype=np.int64)
    d = hand_distance[candidates]
    fits = np.asarray(bent, dtype=bool) & _within_reach(d, reach, tolerance)
    fits &= head_distance[candidates] < head_distance[hand]
    if not fits.any():
        return None
    chosen = np.flatnonzero(fits)
    return points[candidates[chosen[np.argmin(np.abs(d[chosen] - reach))]]].copy()


def usual_underarms(
    perineum: np.ndarray, neck: np.ndarray, left: np.ndarray
) -> dict[int, np.ndarray]:
    """Where the underarms usually are, by body proportion (``USUAL_UNDERARM``).

    A last resort, for when the body gave none: both underarms misplaced
    (``mirror_misplaced_underarms``), as when crossed arms' hands spill their
    rings onto the chest, or held hands and heavy arms resting on the sides
    spill theirs low or their arm branches start on the back's midline.

    Parameters
    ----------
    perineum, neck : (3,) float
    left : (3,) float
        The person's left (unit).

    Returns
    -------
    underarms : dict
        +1 (the person's left) and -1 -> (3,) float, off the body's surface
        (to be snapped to it).
    """
    axis = np.asarray(neck, float) - np.asarray(perineum, float)
    lateral = perpendicular_unit(left, axis)
    centre = perineum + USUAL_UNDERARM["height"] * axis
    offset = USUAL_UNDERARM["offset"] * float(np.linalg.norm(axis)) * lateral
    return {1: centre + offset, -1: centre - offset}


def hanging_underarm(
    underarm: np.ndarray,
    joint: np.ndarray,
    usual: np.ndarray,
    perineum: np.ndarray,
    neck: np.ndarray,
) -> np.ndarray | None:
    """The usual place of a hanging arm's underarm, when the one found lies far from it.

    An arm pressed to the side or resting on the body touches the torso
    along its length, and the hand's rings and the head's arm branch meet
    the torso wherever the contact ends: the underarm found can lie a
    hand's breadth above or below the armpit. Where the arm hangs (its
    elbow at ``HANGING_ARM`` or lower from the underarm) and the found
    underarm lies more than ``HANGING_UNDERARM_REACH`` of the
    perineum-to-neck length from ``usual``, the usual place is the better
    guess (measured on 8 development sets: see notes/segment.md, session 22).

    Parameters
    ----------
    underarm : (3,) float
        The underarm found.
    joint : (3,) float
        The arm's elbow as its rings found it.
    usual : (3,) float
        The usual underarm (``usual_underarms``), snapped to the surface.
    perineum, neck : (3,) float

    Returns
    -------
    underarm : (3,) float or None
        ``usual``, or None to keep the one found.
    """
    underarm, usual = np.asarray(underarm, float), np.asarray(usual, float)
    if not arm_hangs(joint, underarm, perineum, neck):
        return None
    length = np.linalg.norm(np.asarray(neck, float) - np.asarray(perineum, float))
    if np.linalg.norm(underarm - usual) <= HANGING_UNDERARM_REACH * length:
        return None
    return usual


def arm_hangs(
    joint: np.ndarray, underarm: np.ndarray, perineum: np.ndarray, neck: np.ndarray
) -> bool:
    """Whether an arm hangs: its elbow ``HANGING_ARM`` or lower from its underarm.

    Parameters
    ----------
    joint, underarm, perineum, neck : (3,) float
        The elevation is over the plane normal to the perineum-to-neck axis.

    Returns
    -------
    hangs : bool
    """
    axis = np.asarray(neck, float) - np.asarray(perineum, float)
    return elevation(np.asarray(joint, float) - np.asarray(underarm, float), axis) < HANGING_ARM


def mirror_misplaced_underarms(
    underarms: dict[str, np.ndarray],
    sides: dict[str, int],
    perineum: np.ndarray,
    neck: np.ndarray,
    left: np.ndarray,
    min_offset: float,
    min_height: float = MIN_UNDERARM_HEIGHT,
) -> tuple[dict[str, np.ndarray], set[str]]:
    """Replace an underarm that cannot be one by its partner mirrored across the body.

    An underarm from a hand's rings that spilled at a contact can lie on the
    knee (a hand resting on it) or across the chest. It is misplaced if it
    lies lower than ``min_height`` of the perineum-to-neck axis, or nearer
    that axis's midplane, on its own side, than ``min_offset`` of its length.

    Parameters
    ----------
    underarms : dict
        Key -> (3,) float, the two underarms.
    sides : dict
        Key -> +1 (the person's left) or -1: the side each belongs on.
    perineum, neck : (3,) float
    left : (3,) float
        The person's left (unit).
    min_offset, min_height : float
        Shares of the perineum-to-neck length.

    Returns
    -------
    underarms : dict
        The same keys; a misplaced one is its partner's mirror image when
        the partner is not misplaced too.
    misplaced : set
        The keys still misplaced (both, or none).
    """
    axis = neck - perineum
    length = float(np.linalg.norm(axis))
    if length == 0:
        return dict(underarms), set(underarms)
    axis = axis / length
    lateral = perpendicular_unit(left, axis)
    placed = {
        key: float((xyz - perineum) @ axis) >= min_height * length
        and sides[key] * float((xyz - neck) @ lateral) >= min_offset * length
        for key, xyz in underarms.items()
    }
    out = dict(underarms)
    for key, other in zip(underarms, list(underarms)[::-1], strict=True):
        if not placed[key] and placed[other]:
            offset = float((underarms[other] - neck) @ lateral)
            out[key] = underarms[other] - 2.0 * offset * lateral
    return out, set() if any(placed.values()) else set(underarms)
