"""pcseg.landmarks: limb profiles, neck, waist, facing and the arm branches on hand-built bodies."""

import dataclasses

import numpy as np
import pytest
from scipy.spatial import cKDTree

from pcseg.geodesic import geodesic_distances, geodesic_graph
from pcseg.landmarks import (
    JOINT_SHARE,
    arm_branches,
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
    inner_shell_radius,
    joint_search_window,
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
from pcseg.prepare import prepare_scan
from pcseg.segmenter import LEG_HEAD_SHARE
from tests.shapes import SEGMENTS, capsule_surface

UP = np.array([0.0, 0.0, 1.0])

#: the stick person with its hands on its hips: each upper arm goes out and
#: down to the elbow, the forearm comes back in to rest on the torso's side.
HANDS_ON_HIPS = SEGMENTS[:5] + [
    ((-0.2, 0, 1.4), (-0.42, 0, 1.18), 0.045),
    ((-0.42, 0, 1.18), (-0.19, 0, 1.02), 0.04),
    ((0.2, 0, 1.4), (0.42, 0, 1.18), 0.045),
    ((0.42, 0, 1.18), (0.19, 0, 1.02), 0.04),
]


#: the stick person with its arms crossed: the upper arms hang forward to
#: the elbows, the forearms cross in front of the chest, the left one
#: behind, its hand against the right upper arm.
ARMS_CROSSED = SEGMENTS[:5] + [
    ((0.19, 0, 1.42), (0.2, -0.18, 1.14), 0.045),
    ((0.2, -0.18, 1.14), (-0.2, -0.22, 1.2), 0.04),
    ((-0.19, 0, 1.42), (-0.2, -0.18, 1.14), 0.045),
    ((-0.2, -0.18, 1.14), (0.2, -0.3, 1.24), 0.04),
]


#: the stick person holding its hands together in front of the belly.
HANDS_HELD = SEGMENTS[:5] + [
    ((0.19, 0, 1.42), (0.24, -0.05, 1.12), 0.045),
    ((0.24, -0.05, 1.12), (0.03, -0.3, 1.0), 0.04),
    ((-0.19, 0, 1.42), (-0.24, -0.05, 1.12), 0.045),
    ((-0.24, -0.05, 1.12), (-0.03, -0.3, 1.0), 0.04),
]


#: the stick person with its arms hanging a hand's breadth from its sides.
ARMS_HANGING = SEGMENTS[:5] + [
    ((-0.19, 0, 1.42), (-0.27, 0, 0.95), 0.045),
    ((0.19, 0, 1.42), (0.27, 0, 0.95), 0.045),
]


#: torso, a neck that shows 12 cm of its length, and a head.
NECK = [
    ((0, 0, 0.9), (0, 0, 1.3), 0.15),
    ((0, 0, 1.3), (0, 0, 1.6), 0.05),
    ((0, 0, 1.65), (0, 0, 1.72), 0.09),
]


def _working_set(segments, seed):
    """The working points production would use for a dense scan of ``segments``, in its frame."""
    prepared = prepare_scan(capsule_surface(40000, segments, seed=seed), units="m", up="z")
    return prepared.to_input(prepared.working_points)


def _axis_distance(points, a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    t = np.clip((points - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    return np.linalg.norm(points - (a + t[:, None] * (b - a)), axis=1)


@pytest.fixture(scope="module")
def t_pose():
    points = _working_set(SEGMENTS, 3)
    graph = geodesic_graph(points)
    return points, graph


@pytest.fixture(scope="module")
def hands_on_hips():
    points = _working_set(HANDS_ON_HIPS, 4)
    graph = geodesic_graph(points)
    return points, graph


def test_an_arm_s_elbow_is_a_bend_a_forearm_away_else_the_longer_length(t_pose):
    points, graph = t_pose
    tip = int(np.argmax(points[:, 0]))
    d_tip = geodesic_distances(graph, tip)
    prof = limb_profile(points, d_tip, tip, "arm")
    assert not prof.joint_from_bend
    share = JOINT_SHARE["arm"] * prof.root_distance

    def hand_distance(xyz):
        return d_tip[int(np.argmin(np.linalg.norm(points - xyz, axis=1)))]

    # straight: the share of the tip-to-root length, or a longer forearm
    for reach, length in ((0.5 * share, share), (share + 0.08, share + 0.08)):
        joint, from_bend = arm_joint(prof, 0.0, reach)
        assert not from_bend and abs(hand_distance(joint) - length) < 0.03, reach
    # a bend 0.1 m from the hand (rings that spilled at a contact) is no elbow
    wrist = prof.rings.centres[5]
    spilled = dataclasses.replace(prof, joint=wrist, joint_from_bend=True)
    joint, from_bend = arm_joint(spilled, 0.1, reach=0.4)
    assert not from_bend and abs(hand_distance(joint) - max(0.4, share)) < 0.03
    # one a forearm away is kept
    elbow = prof.rings.centres[20]
    bent = dataclasses.replace(prof, joint=elbow, joint_from_bend=True)
    joint, from_bend = arm_joint(bent, 0.41, reach=0.4)
    assert from_bend and np.allclose(joint, elbow)


def test_arm_root_is_where_the_rings_meet_the_torso(t_pose):
    points, graph = t_pose
    tip = int(np.argmax(points[:, 0]))  # the end of the +x arm, x = 0.795
    prof = limb_profile(points, geodesic_distances(graph, tip), tip, "arm")
    # the torso's side is at x = 0.15; the root ring lies on the arm, near it
    assert 0.15 < prof.root_centre[0] < 0.35
    assert np.all(points[prof.root_ring, 0] > 0.12)
    # a straight arm: the elbow at the anthropometric share, inside the arm
    assert not prof.joint_from_bend
    assert abs(prof.joint[2] - 1.4) < 0.03 and 0.35 < prof.joint[0] < 0.6
    assert prof.root_jump > 1.5
    # the arm's radius at its top (0.045), not the torso's
    assert 0.035 < prof.root_radius < 0.06
    # a point on the forearm's axis, halfway from the hand to the elbow
    mid = distal_axis_point(prof)
    assert abs(mid[2] - 1.4) < 0.02 and abs(mid[1]) < 0.02
    assert prof.joint[0] < mid[0] < points[tip, 0]


def test_the_crotch_is_where_the_feet_meet_not_a_lower_hand():
    # an arm hangs in front of the body, in its midplane, to below the crotch:
    # its hand is as far from one foot as from the other, and lower
    hanging = SEGMENTS[:5] + [((0, -0.14, 1.3), (0, -0.3, 0.6), 0.04)]
    points = _working_set(hanging, 7)
    graph = geodesic_graph(points)
    feet = [
        int(np.argmin(np.where(side, points[:, 2], np.inf)))
        for side in (points[:, 0] < 0, points[:, 0] > 0)
    ]
    d_left, d_right = (geodesic_distances(graph, f) for f in feet)
    node = perineum_node(points, d_left, d_right, 0.6, 0.6, UP)
    # the torso's bottom is at z = 0.8, between the legs' tops
    assert np.linalg.norm(points[node] - np.array([0.0, 0.0, 0.8])) < 0.06, points[node]


def test_the_crotch_is_never_up_at_the_neck():
    # root rings that wrap both pressed thighs put the "hips" 2 cm apart off
    # the midline; between them the only points equally far from both feet
    # are at the neck, nearer the crown than any crotch
    points = np.array(
        [[-0.1, 0, 0], [0.1, 0, 0], [0, 0, 0.8], [0.05, 0, 1.0], [0.05, 0, 1.5], [0, 0, 1.7]]
    )
    d_left = np.array([0.0, 0.3, 0.9, 1.0, 1.5, 1.7])
    d_right = np.array([0.3, 0.0, 0.9, 1.1, 1.5, 1.7])
    d_head = np.array([1.8, 1.8, 0.9, 0.7, 0.15, 0.0])
    hips = (np.array([0.04, 0, 0.7]), np.array([0.06, 0, 0.7]))
    assert perineum_node(points, d_left, d_right, 0.6, 0.6, UP, hips=hips) == 4
    node = perineum_node(points, d_left, d_right, 0.6, 0.6, UP, hips=hips, d_head=d_head)
    assert points[node][2] < 1.2


def test_thighs_pressed_together_have_their_crotch_at_the_torso_not_where_they_part():
    # the thighs touch from the torso's bottom (z = 0.8) down to z = 0.4:
    # the feet's wavefronts meet first at the bottom of the contact
    legs = [((s * 0.055, 0, 0.9), (s * 0.08, 0, 0.08), 0.07) for s in (-1, 1)]
    points = _working_set(SEGMENTS[:3] + legs + SEGMENTS[5:], 7)
    graph = geodesic_graph(points)
    feet = [
        int(np.argmin(np.where(side, points[:, 2], np.inf)))
        for side in (points[:, 0] < 0, points[:, 0] > 0)
    ]
    d_left, d_right = (geodesic_distances(graph, f) for f in feet)
    crown = int(np.argmax(points[:, 2]))
    d_head = geodesic_distances(graph, crown)
    low = perineum_node(points, d_left, d_right, 0.6, 0.6, UP, d_head=d_head)
    assert points[low][2] < 0.6
    # no nearer a foot than its leg's root floor, the crotch is the torso's bottom
    floors = (LEG_HEAD_SHARE * d_left[crown], LEG_HEAD_SHARE * d_right[crown])
    node = perineum_node(points, d_left, d_right, 0.6, 0.6, UP, d_head=d_head, floors=floors)
    assert np.linalg.norm(points[node] - np.array([0.0, 0.0, 0.8])) < 0.06, points[node]


def _squatting_leg(side):
    """Thigh forward and down to a knee at 50 cm, shin down to the ankle, foot forward."""
    x = side * 0.1
    return [
        ((x, 0, 0.88), (x, -0.4, 0.5), 0.075),
        ((x, -0.4, 0.5), (x, -0.34, 0.08), 0.05),
        ((x, -0.34, 0.05), (x, -0.52, 0.05), 0.04),
    ]


def test_a_squatting_leg_has_its_root_past_the_knee_when_sought_past_the_crotch():
    points = _working_set(SEGMENTS[:3] + _squatting_leg(-1) + _squatting_leg(1), 8)
    graph = geodesic_graph(points)
    toes = [int(np.argmin(np.where(points[:, 0] * s > 0, points[:, 1], np.inf))) for s in (1, -1)]
    d_toe = [geodesic_distances(graph, t) for t in toes]
    # the rings fan out round the bent knee as if it were the torso
    knee_root = limb_profile(points, d_toe[0], toes[0], "leg")
    assert knee_root.root_centre[2] < 0.6
    crotch = perineum_node(points, *d_toe, knee_root.root_distance, knee_root.root_distance, UP)
    assert np.linalg.norm(points[crotch] - np.array([0, 0, 0.8])) < 0.06
    leg = limb_profile(points, d_toe[0], toes[0], "leg", 0.8 * d_toe[0][crotch])
    # the root at the hip, the knee at the bend
    assert leg.root_centre[2] > 0.75 and abs(leg.root_centre[1]) < 0.12
    assert np.linalg.norm(leg.joint - np.array([0.1, -0.4, 0.5])) < 0.06, leg.joint


def test_a_straight_leg_has_its_knee_above_the_ankle_bend():
    # long feet pointing forward: the leg's axis turns by 90 degrees at the ankle
    feet = [((s * 0.12, 0, 0.06), (s * 0.12, -0.28, 0.04), 0.045) for s in (-1, 1)]
    points = _working_set(SEGMENTS + feet, 9)
    toe = int(np.argmin(np.where(points[:, 0] > 0, points[:, 1], np.inf)))
    leg = limb_profile(points, geodesic_distances(geodesic_graph(points), toe), toe, "leg")
    assert leg.root_centre[2] > 0.75
    # no bend past the ankle: the knee at the anthropometric share, on the leg's axis
    assert not leg.joint_from_bend
    assert 0.35 < leg.joint[2] < 0.6 and abs(leg.joint[1]) < 0.03


def test_a_straight_leg_s_knee_can_be_given_as_a_distance_from_the_toes():
    feet = [((s * 0.12, 0, 0.06), (s * 0.12, -0.28, 0.04), 0.045) for s in (-1, 1)]
    points = _working_set(SEGMENTS + feet, 9)
    toe = int(np.argmin(np.where(points[:, 0] > 0, points[:, 1], np.inf)))
    d_toe = geodesic_distances(geodesic_graph(points), toe)
    shared = limb_profile(points, d_toe, toe, "leg")
    given = limb_profile(points, d_toe, toe, "leg", joint_distance=0.6)
    # the knee's ring is the one 0.6 m from the toes, on the leg's axis
    knee_ring = np.flatnonzero(np.abs(d_toe - 0.6) < 0.01)
    assert np.linalg.norm(given.joint - points[knee_ring].mean(axis=0)) < 0.03
    assert abs(given.joint[2] - shared.joint[2]) > 0.05
    # the rest of the profile does not change
    assert given.root_distance == shared.root_distance


def test_a_leg_s_joint_is_searched_past_the_ankle_even_when_its_root_came_early():
    # a leg's root at the crotch, 1.0 m from the toes: the window's shares decide
    assert joint_search_window(50, "leg") == (22, 42)
    # a folded leg's root found 0.6 m from the toes: the shares alone would
    # start at 0.26 m, on the ankle's bend seen from the toes
    lo, hi = joint_search_window(30, "leg")
    assert lo * 0.02 >= 0.38 and hi == 25
    # an arm's window is the shares' alone
    assert joint_search_window(30, "arm") == (10, 25)


def test_a_tip_on_the_heel_climbs_to_the_toes_beyond_one_search_radius():
    # long feet pointing forward (-y); the heel lies 0.4 m from the toes on the surface
    feet = [((s * 0.12, 0, 0.06), (s * 0.12, -0.28, 0.04), 0.045) for s in (-1, 1)]
    points = _working_set(SEGMENTS + feet, 12)
    graph = geodesic_graph(points)
    low = points[:, 2] < 0.15
    heels = [
        int(np.argmax(np.where(low & (s * points[:, 0] > 0), points[:, 1], -np.inf)))
        for s in (-1, 1)
    ]
    toes = [
        int(np.argmin(np.where(low & (s * points[:, 0] > 0), points[:, 1], np.inf)))
        for s in (-1, 1)
    ]
    hands = [int(np.argmax(s * points[:, 0])) for s in (-1, 1)]
    tips = np.array([int(np.argmax(points[:, 2])), *hands, *heels])
    d = geodesic_distances(graph, tips)
    assert np.all(d[[3, 4], toes] > 0.3)
    climbed, climbed_d = refine_tips(graph, tips, d)
    for foot, toe in zip((3, 4), toes, strict=True):
        assert np.linalg.norm(points[climbed[foot]] - points[toe]) < 0.05
    assert np.allclose(climbed_d, geodesic_distances(graph, climbed))
    # one step of the search stops short of the toes
    one_step, _ = refine_tips(graph, tips, d, max_rounds=1)
    assert all(
        points[one_step[f], 1] > points[t, 1] + 0.05 for f, t in zip((3, 4), toes, strict=True)
    )
    # a limit holds for the whole climb, measured from where the tip started
    limit = np.array([np.inf, np.inf, np.inf, 0.2, 0.2])
    held, _ = refine_tips(graph, tips, d, max_move=limit)
    assert np.all(d[[3, 4], held[[3, 4]]] <= 0.2)


#: the stick person seated on nothing: thighs forward, shins down, feet forward.
SEATED = SEGMENTS[:3] + SEGMENTS[5:]
for _s in (-1, 1):
    SEATED += [
        ((_s * 0.1, 0, 0.9), (_s * 0.1, -0.45, 0.9), 0.07),
        ((_s * 0.1, -0.45, 0.9), (_s * 0.1, -0.45, 0.47), 0.055),
        ((_s * 0.1, -0.45, 0.47), (_s * 0.1, -0.65, 0.45), 0.045),
    ]


def test_a_bent_knee_is_its_kneecap_candidate_taken_into_the_leg():
    points = _working_set(SEATED, 14)
    graph = geodesic_graph(points)
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    toes = [near([s * 0.1, -0.7, 0.45]) for s in (1, -1)]
    d_toe, d_other = geodesic_distances(graph, toes)
    leg = limb_profile(points, d_toe, toes[0], "leg")
    assert leg.joint_from_bend
    crotch = float(d_toe[near([0.0, 0.0, 0.82])])
    kneecap = near([0.1, -0.53, 0.92])
    knee = kneecap_knee(points, leg, d_toe, d_other, crotch, np.array([kneecap]), UP)
    assert knee is not None and np.linalg.norm(knee - [0.1, -0.45, 0.9]) < 0.04, knee
    # the heel, the other knee and the hip are no kneecap of this leg
    for other in ([0.1, -0.4, 0.42], [-0.1, -0.53, 0.92], [0.1, 0.05, 0.85]):
        assert (
            kneecap_knee(points, leg, d_toe, d_other, crotch, np.array([near(other)]), UP) is None
        )
    # several: the one nearest the bend's joint
    both = np.array([near([0.1, -0.4, 0.42]), kneecap, near([0.1, -0.3, 0.97])])
    assert np.linalg.norm(kneecap_knee(points, leg, d_toe, d_other, crotch, both, UP) - knee) < 0.06
    # a leg without a bend keeps its knee
    straight = dataclasses.replace(leg, joint_from_bend=False)
    assert kneecap_knee(points, straight, d_toe, d_other, crotch, np.array([kneecap]), UP) is None


def test_a_hand_resting_on_the_hip_finds_its_elbow_at_the_forearm_length():
    # the arm hangs with its hand against the hip, where the leg meets the torso
    arm = [((0.22, 0, 1.42), (0.25, 0, 1.12), 0.045), ((0.25, 0, 1.12), (0.2, 0, 0.84), 0.04)]
    points = _working_set(SEGMENTS[:5] + arm, 10)
    graph = geodesic_graph(points)
    tip = int(np.argmin(np.linalg.norm(points - np.array([0.21, 0, 0.8]), axis=1)))
    d_hand = geodesic_distances(graph, tip)
    # the hand's rings spill onto the hip: its root is there, not at the shoulder
    spilled = limb_profile(points, d_hand, tip, "arm")
    assert spilled.root_centre[2] < 1.0
    # the ring one forearm (tip to elbow, 32 cm) from the hand is round the elbow
    elbow = elbow_at_reach(points, graph, d_hand, 0.32, np.array([0.17, 0, 1.35]))
    assert np.linalg.norm(elbow - np.array([0.25, 0, 1.12])) < 0.05, elbow
    assert elbow_at_reach(points, graph, d_hand, 5.0, np.zeros(3)) is None


def test_neck_base_is_where_the_rings_spread_onto_the_shoulders():
    points = _working_set(NECK, 6)
    graph = geodesic_graph(points)
    top = int(np.argmax(points[:, 2]))
    centre, ring, confidence = neck_centre(points, geodesic_distances(graph, top))
    # the neck leaves the torso's top cap at z = 1.44 and meets the head at 1.56
    assert np.linalg.norm(centre[:2]) < 0.02
    assert 1.38 < centre[2] < 1.50, centre
    assert len(ring) and confidence > 0.5


#: a crown narrower than the neck for its first 0.2 m (a tall, narrow head)
TALL_HEAD = [
    ((0, 0, 0.9), (0, 0, 1.3), 0.17),
    ((0, 0, 1.3), (0, 0, 1.56), 0.075),
    ((0, 0, 1.64), (0, 0, 1.68), 0.09),
    ((0, 0, 1.70), (0, 0, 1.80), 0.055),
]


@pytest.mark.parametrize("seed", range(3))
def test_the_neck_lies_below_the_head_s_widest_ring(seed):
    # the crown's rings, narrower than the neck, were taken for it
    points = _working_set(TALL_HEAD, seed)
    graph = geodesic_graph(points)
    top = int(np.argmax(points[:, 2]))
    centre, _, _ = neck_centre(points, geodesic_distances(graph, top))
    assert 1.30 < centre[2] < 1.56, centre


def test_waist_is_the_narrowest_section():
    rng = np.random.default_rng(0)
    z = rng.uniform(0.0, 1.0, 20000)
    radius = 0.12 + 0.5 * (z - 0.45) ** 2  # narrowest at z = 0.45
    angle = rng.uniform(0, 2 * np.pi, len(z))
    points = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), z])
    centre, ring, confidence = waist_centre(
        points, np.ones(len(z), bool), np.array([0, 0, 0.0]), np.array([0, 0, 1.0])
    )
    assert abs(centre[2] - 0.45) < 0.04
    assert np.all(np.abs(points[ring, 2] - centre[2]) < 0.05)
    # the confidence tells a waist from none (each slab's innermost shell
    # is its narrowest part, so the girths differ less than mean radii do)
    cylinder = np.column_stack([0.12 * np.cos(angle), 0.12 * np.sin(angle), z])
    _, _, flat = waist_centre(
        cylinder, np.ones(len(z), bool), np.array([0, 0, 0.0]), np.array([0, 0, 1.0])
    )
    assert confidence > 0.3 > 0.1 > flat


def test_waist_girths_hold_enough_points_on_a_sparse_torso():
    # about 2,000 points and a shallow waist, as on a working set: a slab one
    # slice step thick holds some 30 points and dips by chance (up to 0.09 off
    # on these seeds at half_thickness=0.01)
    errors = []
    for seed in range(10):
        rng = np.random.default_rng(seed)
        z = rng.uniform(0.0, 1.0, 2000)
        radius = 0.12 + 0.1 * (z - 0.45) ** 2
        angle = rng.uniform(0, 2 * np.pi, len(z))
        points = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), z])
        points += rng.normal(0.0, 0.004, points.shape)
        centre, ring, _ = waist_centre(
            points, np.ones(len(z), bool), np.array([0, 0, 0.0]), np.array([0, 0, 1.0])
        )
        errors.append(abs(centre[2] - 0.45))
        # the section handed on is one slice step thick, round the centre
        assert np.all(np.abs(points[ring, 2] - centre[2]) < 0.03)
    assert max(errors) < 0.06, errors


def _surface_of_revolution(rng, n, radius_at):
    z = rng.uniform(0.0, 1.0, n)
    radius, angle = radius_at(z), rng.uniform(0, 2 * np.pi, n)
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle), z])


def _pressed_arm(rng, n, x, radius, torso_radius_at):
    """A vertical cylinder from z 0.3 to 0.6 at ``x``, less what lies inside the torso."""
    z = rng.uniform(0.3, 0.6, n)
    angle = rng.uniform(0, 2 * np.pi, n)
    points = np.column_stack([x + radius * np.cos(angle), radius * np.sin(angle), z])
    inside = np.hypot(points[:, 0], points[:, 1]) < torso_radius_at(points[:, 2]) - 1e-3
    return points[~inside]


def test_the_inner_shell_of_a_slab_leaves_out_an_arm_resting_on_it():
    # a torso section of radius 0.12 with an arm pressed to its side
    rng = np.random.default_rng(0)
    slab = _surface_of_revolution(rng, 8000, lambda z: np.full_like(z, 0.12))
    slab = np.vstack([slab, _pressed_arm(rng, 900, 0.165, 0.045, lambda z: 0.12)])
    slab = slab[np.abs(slab[:, 2] - 0.45) < 0.04]
    axis = np.array([0.0, 0, 1])
    flat = slab[:, :2] - slab[:, :2].mean(axis=0)
    assert slab[:, 0].mean() > 0.03  # the arm pulls the mean its way
    assert abs(np.mean(np.linalg.norm(flat, axis=1)) - 0.12) > 0.004
    # from the slab's mean, or from an axis a few centimetres off
    for start in (None, np.array([0.03, -0.02, 0.0])):
        radius, centre = inner_shell_radius(slab, axis, start)
        assert radius == pytest.approx(0.12, abs=0.002)
        assert np.linalg.norm(centre[:2]) < 0.005
        assert centre[2] == pytest.approx(slab[:, 2].mean())


def test_a_forearm_standing_out_from_the_torso_is_off_its_inner_shell():
    # a torso of radius 0.12 (perineum at z 0, neck at 0.5) and a forearm
    # 0.06-0.3 m out from its side, as the torso's rings take one in where
    # a hand on the hip joins it to them (the margin is 0.08 x 0.5 m)
    rng = np.random.default_rng(0)
    torso = _surface_of_revolution(rng, 20000, lambda z: np.full_like(z, 0.12))
    t = rng.uniform(0.0, 1.0, 1500)
    forearm = np.column_stack([0.18 + 0.24 * t, rng.normal(0, 0.02, 1500), 0.45 + 0.3 * t])
    points = np.vstack([torso, forearm])
    mask = np.ones(len(points), dtype=bool)
    mask[:100] = False  # only the masked points count
    on = on_inner_shell(points, mask, np.zeros(3), np.array([0.0, 0, 0.5]))
    assert on[100 : len(torso)].all()
    assert not on[:100].any()
    assert not on[len(torso) :].any()
    # with the torso left out, the forearm is a shell of its own
    alone = on_inner_shell(
        points,
        np.r_[np.zeros(len(torso), bool), np.ones(1500, bool)],
        np.zeros(3),
        np.array([0.0, 0, 0.5]),
    )
    assert alone[len(torso) :].mean() > 0.3


def test_the_waist_is_not_where_the_arms_rest_on_the_torso():
    # forearms pressed to the sides from z 0.3 to 0.6 widened the mean
    # girths round the narrowest section (z 0.45): the waist came out at 0.285
    rng = np.random.default_rng(0)
    radius_at = lambda z: 0.12 + 0.5 * (z - 0.45) ** 2  # noqa: E731
    points = np.vstack(
        [_surface_of_revolution(rng, 20000, radius_at)]
        + [_pressed_arm(rng, 3000, side * 0.165, 0.045, radius_at) for side in (-1, 1)]
    )
    centre, _, _ = waist_centre(
        points, np.ones(len(points), bool), np.zeros(3), np.array([0, 0, 1.0])
    )
    assert abs(centre[2] - 0.45) < 0.03, centre


def test_the_waist_is_the_middle_of_the_narrowest_plateau():
    # the torso is as narrow from z 0.35 to 0.55; a dip of 0.7% of the girth
    # at 0.53 took the waist to the plateau's edge (0.52)
    rng = np.random.default_rng(0)
    plateau = lambda z: (  # noqa: E731
        0.12
        + 0.5 * np.maximum(np.abs(z - 0.45) - 0.1, 0) ** 2
        - 0.0008 * np.exp(-(((z - 0.53) / 0.02) ** 2))
    )
    points = _surface_of_revolution(rng, 20000, plateau)
    centre, _, _ = waist_centre(
        points, np.ones(len(points), bool), np.zeros(3), np.array([0, 0, 1.0])
    )
    assert abs(centre[2] - 0.45) < 0.03, centre


def test_the_feet_give_the_facing_direction():
    # a leg with its foot pointing to -y: the toe tip lies in front of the ankle
    leg = [((0.12, 0, 0.9), (0.12, 0, 0.08), 0.07), ((0.12, 0, 0.05), (0.12, -0.2, 0.05), 0.04)]
    points = _working_set(leg, 5)
    graph = geodesic_graph(points)
    tip = int(np.argmin(points[:, 1]))
    foot = limb_profile(points, geodesic_distances(graph, tip), tip, "leg")
    front, confidence = facing_direction(points, [foot], UP)
    assert front @ np.array([0, -1.0, 0]) > 0.95
    assert abs(front @ UP) < 1e-9
    assert confidence > 0.5


@pytest.mark.parametrize("body", ["t_pose", "hands_on_hips"])
def test_arm_branches_are_the_arms_beside_the_torso(body, request):
    points, graph = request.getfixturevalue(body)
    top = int(np.argmax(points[:, 2]))
    d_head = geodesic_distances(graph, top)
    neck = np.array([0.0, 0.0, 1.45])
    near_neck = np.abs(points[:, 2] - 1.45) < 0.015
    side, beside, armpits, _ = arm_branches(
        points, graph, d_head, neck, float(np.median(d_head[near_neck])), np.array([1.0, 0, 0]), UP
    )
    segments = SEGMENTS[5:] if body == "t_pose" else HANDS_ON_HIPS[5:]
    radius = 0.06
    left_arm = np.min([_axis_distance(points, a, b) for a, b, _ in segments if a[0] > 0], axis=0)
    right_arm = np.min([_axis_distance(points, a, b) for a, b, _ in segments if a[0] < 0], axis=0)
    # the torso's rings beside the arms are marked, from a little below the armpits down
    torso = _axis_distance(points, *SEGMENTS[0][:2]) < 0.16
    beside_arms = torso & (points[:, 2] > 1.0) & (points[:, 2] < 1.15)
    assert beside[beside_arms].mean() > 0.8, body
    for sign, arm in ((1, left_arm), (-1, right_arm)):
        found = side == sign
        assert found.sum() > 50, (body, sign)
        # what the branch holds is arm, almost all of it
        assert (arm[found] < radius).mean() > 0.9, (body, sign)
        # and hardly any arm is marked as torso (a hand resting on the hip
        # merges into the torso's ring where it touches)
        assert (arm[beside] > radius).mean() > 0.95, (body, sign)
        # and the upper arm of a hand resting on the hip is in it
        if body == "hands_on_hips":
            upper = _axis_distance(points, *segments[0 if sign < 0 else 2][:2]) < radius
            upper &= points[:, 2] < 1.3  # below the armpit
            assert found[upper].mean() > 0.6, sign
        # the branch starts under the arm, on the torso's side: at the
        # armpit (z = 1.355) on hands_on_hips; the T-pose's bands, which
        # start from the arm tops at the test's neck height, reach the torso
        # only lower down
        armpit = points[armpits[sign]]
        assert abs(armpit[0] - sign * 0.15) < 0.03, (body, sign)
        low = 1.3 if body == "hands_on_hips" else 1.1
        assert low < armpit[2] < 1.4, (body, sign)


def test_the_higher_underarm_wins_unless_above_the_neck():
    perineum, neck = np.array([0, 0, 0.8]), np.array([0, 0, 1.5])
    spilled, pit = np.array([0.15, 0, 1.0]), np.array([0.17, 0, 1.3])
    assert np.array_equal(higher_underarm(spilled, pit, perineum, neck), pit)
    assert np.array_equal(higher_underarm(pit, spilled, perineum, neck), pit)
    # a branch that starts at the shoulder's top, above the neck base
    shoulder_top = np.array([0.15, 0, 1.52])
    assert np.array_equal(higher_underarm(spilled, shoulder_top, perineum, neck), spilled)


def _armpit_corner():
    """A torso's side wall (x = 0, below z = 1.3) meeting an arm's level underside (z = 1.3).

    Returns the points (w, 3) on a 5 mm grid and an upright ring across the
    corner: down the wall to z = 1.2 and out along the underside to x = 0.04.
    """
    y = np.arange(-0.1, 0.1001, 0.005)
    wall = np.array([(0.0, b, c) for b in y for c in np.arange(1.1, 1.3, 0.005)])
    under = np.array([(a, b, 1.3) for b in y for a in np.arange(0.0, 0.2, 0.005)])
    points = np.vstack([wall, under])
    ring = np.flatnonzero(
        ((points[:, 0] == 0) & (points[:, 2] >= 1.2) & (np.abs(points[:, 1]) > 0.04))
        | ((points[:, 2] == 1.3) & (points[:, 0] <= 0.04) & (np.abs(points[:, 1]) < 0.04))
    )
    return points, ring


def test_an_upright_root_ring_s_underarm_is_where_the_corner_turns_level():
    points, ring = _armpit_corner()
    tree = cKDTree(points)
    node = ring_underarm(points, tree, ring, np.array([-0.15, 0, 1.4]), UP)
    # the lowest ring point (z = 1.2) is down the wall; the underarm is on
    # the level underside, nearest the shoulders' midline
    assert points[node, 2] == pytest.approx(1.3)
    assert 0.0 < points[node, 0] <= 0.04
    # with no level points (all of the ring on the wall) the lowest is taken
    on_wall = ring[points[ring, 0] == 0]
    node = ring_underarm(points, tree, on_wall, np.array([-0.15, 0, 1.4]), UP)
    assert points[node, 2] == pytest.approx(points[on_wall, 2].min())


def test_a_lying_root_ring_s_underarm_is_its_lowest_point():
    # the same ring turned to lie flat (a raised arm's): no sagging to mend
    points, ring = _armpit_corner()
    flat = points[:, [2, 1, 0]] * np.array([1.0, 1.0, -1.0]) + np.array([0, 0, 2.0])
    node = ring_underarm(flat, cKDTree(flat), ring, np.array([0.0, 0, 1.0]), UP)
    offset = flat[ring] - np.array([0.0, 0, 1.0])
    score = flat[ring, 2] + np.linalg.norm(offset[:, :2], axis=1)
    assert node == ring[np.argmin(score)]


def _torso_and_arm(elevation, extra=()):
    """A torso capsule (radius 0.15 round the z axis) and an upper arm leaving it at z = 1.4.

    The arm (radius 0.045) runs from (0.18, 0, 1.4) out along +x, tilted
    down by ``elevation`` degrees. Returns the points, the arm's elbow and
    root-ring centre, and the lowest point of the crease where the arm
    meets the torso's side (x = 0.15, y = 0).
    """
    tilt = np.radians(elevation)
    out = np.array([np.cos(tilt), 0.0, np.sin(tilt)])
    shoulder = np.array([0.18, 0.0, 1.4])
    segments = [((0, 0, 0.9), (0, 0, 1.5), 0.15), (shoulder, shoulder + 0.3 * out, 0.045)]
    points = capsule_surface(40000, [*segments, *extra], seed=1)
    # the crease's lowest point: on the torso's side, 0.045 from the arm's axis
    z = np.linspace(1.0, 1.4, 4001)
    side = np.column_stack([np.full_like(z, 0.15), np.zeros_like(z), z]) - shoulder
    off_axis = np.linalg.norm(side - np.outer(side @ out, out), axis=1)
    crease = np.array([0.15, 0.0, z[np.argmin(np.abs(off_axis - 0.045))]])
    return points, shoulder + 0.25 * out, shoulder + 0.02 * out, crease


@pytest.mark.parametrize("elevation", [-40.0, -15.0, 0.0])
def test_an_arm_held_away_has_its_underarm_where_its_underside_meets_the_torso(elevation):
    points, elbow, root, crease = _torso_and_arm(elevation)
    underarm = underside_underarm(points, cKDTree(points), elbow, root, 0.045, UP)
    assert underarm is not None
    assert np.linalg.norm(underarm - crease) < 0.015


def test_an_arm_branch_lost_at_the_shoulders_is_sought_again_below():
    # on some scans of the stick person the head's band just below the neck
    # falls into two halves at the shoulders; the half that is not the
    # torso's starts a branch there that ends two bands on, above the arm
    lost_without = []
    for seed in range(1, 6):
        points = _working_set(ARMS_HANGING, seed)
        graph = geodesic_graph(points)
        d_head = geodesic_distances(graph, int(np.argmax(points[:, 2])))
        near_neck = np.abs(points[:, 2] - 1.45) < 0.015
        args = (points, graph, d_head, np.array([0.0, 0, 1.45]))
        args += (float(np.median(d_head[near_neck])), np.array([1.0, 0, 0]), UP)
        for restart in (False, True):
            side, _, armpits, _ = arm_branches(*args, restart_short=restart)
            for sign, (a, b, _) in ((-1, ARMS_HANGING[5]), (1, ARMS_HANGING[6])):
                arm = (_axis_distance(points, a, b) < 0.06) & (points[:, 2] < 1.25)
                found = (side[arm] == sign).mean() > 0.9
                if not restart:
                    lost_without.append(not found)
                    continue
                # restarted, every branch holds its arm below the armpit,
                # and starts at the torso's side under the shoulder
                assert found, (seed, sign)
                x, _, z = points[armpits[sign]]
                assert 0.12 < sign * x < 0.2 and 1.15 < z < 1.38, (seed, sign, x, z)
    # (the split happens on some of these scans, not on all)
    assert 0 < sum(lost_without) < len(lost_without)


def test_a_hanging_or_raised_arm_has_no_underside_underarm():
    for elevation in (-70.0, 40.0):
        points, elbow, root, _ = _torso_and_arm(elevation)
        assert underside_underarm(points, cKDTree(points), elbow, root, 0.045, UP) is None


def test_an_arm_lying_on_something_has_no_underside_underarm():
    # a level arm resting on a block the whole way from the elbow to the torso
    block = [((0.1, 0, 1.25), (0.5, 0, 1.25), 0.11)]
    points, elbow, root, _ = _torso_and_arm(0.0, block)
    assert underside_underarm(points, cKDTree(points), elbow, root, 0.045, UP) is None
    # and one whose underside meets a hip below the elbow, not the armpit
    hip = [((0.3, -0.1, 1.0), (0.3, 0.1, 1.0), 0.2)]
    points, elbow, root, _ = _torso_and_arm(-40.0, hip)
    assert underside_underarm(points, cKDTree(points), elbow, root, 0.045, UP) is None


def _hands_on_hips_branches(hands_on_hips):
    points, graph = hands_on_hips
    top = int(np.argmax(points[:, 2]))
    d_head = geodesic_distances(graph, top)
    near_neck = np.abs(points[:, 2] - 1.45) < 0.015
    return arm_branches(
        points,
        graph,
        d_head,
        np.array([0.0, 0, 1.45]),
        float(np.median(d_head[near_neck])),
        np.array([1.0, 0, 0]),
        UP,
    )


def test_the_head_s_arm_branch_bends_at_the_elbow_of_a_hand_on_the_hip(hands_on_hips):
    points, graph = hands_on_hips
    axes = _hands_on_hips_branches(hands_on_hips)[3]
    for sign in (1, -1):
        axis = axes[sign]
        # from the armpit down
        assert axis[0][2] > 1.3 and np.all(sign * axis[:, 0] > 0.1), sign
        hand = int(np.argmin(np.linalg.norm(points - [sign * 0.19, 0, 1.0], axis=1)))
        d_hand = geodesic_distances(graph, hand)
        along = d_hand[[int(np.argmin(np.linalg.norm(points - c, axis=1))) for c in axis]]
        elbow = elbow_on_branch(axis, along, 0.3)
        assert np.linalg.norm(elbow - [sign * 0.42, 0, 1.18]) < 0.06, (sign, elbow)


def test_a_bent_candidate_a_forearm_from_the_hand_is_its_elbow(hands_on_hips):
    points, graph = hands_on_hips
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    d_head = geodesic_distances(graph, int(np.argmax(points[:, 2])))
    hand = near([0.17, 0, 0.98])
    d_hand = geodesic_distances(graph, hand)
    # HKS candidates: both elbows held out, the left shoulder, the right hand
    elbow, other_elbow = near([0.47, 0, 1.18]), near([-0.47, 0, 1.18])
    candidates = np.array([near([0.2, 0, 1.5]), other_elbow, elbow, near([-0.17, 0, 0.98])])
    bent = np.array([bent_tip(graph, geodesic_distances(graph, c), d_head) for c in candidates])
    assert bent.tolist() == [False, True, True, False]
    found = bent_elbow(points, d_hand, d_head, hand, candidates, bent, 0.3)
    assert np.array_equal(found, points[elbow])
    # no bend a forearm from the hand: no answer (the other elbow lies an
    # arm and the shoulders farther)
    others = [0, 1, 3]
    assert bent_elbow(points, d_hand, d_head, hand, candidates[others], bent[others], 0.3) is None
    # nor when the forearm expected is far longer
    assert bent_elbow(points, d_hand, d_head, hand, candidates, bent, 0.8) is None
    # nor a bend farther from the head than the hand (a knee beside a hand
    # resting on the thigh)
    assert bent_elbow(points, d_hand, -d_head, hand, candidates, bent, 0.3) is None


def test_a_branch_s_turn_at_the_wrist_is_no_elbow():
    # a sitting arm: down the upper arm, a 40 degree bend at the elbow
    # (z 1.1), down the forearm, and a sharp turn forward at the wrist onto
    # the thigh, a hand's length from the tip
    upper = np.column_stack([np.full(12, 0.2), np.zeros(12), np.linspace(1.4, 1.1, 12)])
    step = np.linspace(0.025, 0.25, 10)[:, None]
    forearm = upper[-1] + step * [0.0, np.sin(np.radians(40)), -np.cos(np.radians(40))]
    hand = forearm[-1] + np.linspace(0.025, 0.1, 4)[:, None] * [0.0, 1.0, 0.0]
    axis = np.vstack([upper, forearm, hand])
    lengths = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(axis, axis=0), axis=1))]
    hand_distance = lengths[-1] - lengths + 0.08
    elbow = elbow_on_branch(axis, hand_distance, 0.35)
    assert np.linalg.norm(elbow - upper[-1]) < 0.05, elbow


def test_a_straight_branch_gives_its_end_as_elbow_only_at_a_forearm_s_reach():
    axis = np.column_stack([np.full(20, 0.2), np.zeros(20), np.linspace(1.4, 1.02, 20)])
    hand_distance = np.linspace(0.7, 0.3, 20)
    assert np.allclose(elbow_on_branch(axis, hand_distance, 0.3), axis[-1])
    # a branch that ran down to the hand (or stopped at the shoulder) holds no elbow
    assert elbow_on_branch(axis, hand_distance - 0.25, 0.3) is None
    assert elbow_on_branch(axis, hand_distance + 0.4, 0.3) is None
    assert elbow_on_branch(axis[:2], hand_distance[:2], 0.3) is None


def test_a_hand_on_the_hip_keeps_its_tip_on_the_hand(hands_on_hips):
    points, graph = hands_on_hips
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    top = int(np.argmax(points[:, 2]))
    tips = np.array([top, near([-0.19, 0, 1.03]), near([0.19, 0, 1.03]), near([-0.1, 0, 0])])
    tips = np.append(tips, near([0.1, 0, 0]))
    d = geodesic_distances(graph, tips)
    # the body's centre is nearer the hand than its elbow: unlimited, the
    # tip runs up the forearm
    free, _ = refine_tips(graph, tips, d)
    assert d[1][free[1]] > 0.15
    limit = np.array([np.inf, 0.15, 0.15, np.inf, np.inf])
    kept, _ = refine_tips(graph, tips, d, max_move=limit)
    assert np.all(d[[1, 2], kept[[1, 2]]] <= 0.15)
    assert np.linalg.norm(points[kept[1]] - [-0.19, 0, 1.02]) < 0.08
    assert np.array_equal(kept[[0, 3, 4]], free[[0, 3, 4]])


def test_a_misplaced_underarm_takes_its_partner_s_place_mirrored():
    perineum, neck, left = np.array([0, 0, 0.8]), np.array([0, 0, 1.5]), np.array([1.0, 0, 0])
    sides = {"fp3": 1, "fp6": -1}
    good = {"fp3": np.array([0.18, 0.02, 1.3]), "fp6": np.array([-0.17, 0.0, 1.31])}
    same, misplaced = mirror_misplaced_underarms(good, sides, perineum, neck, left, 0.15)
    assert not misplaced
    assert all(np.array_equal(same[k], good[k]) for k in good)
    # on the knee (too low), or across the chest (on the other side)
    for wrong in (np.array([-0.2, 0.3, 0.6]), np.array([0.05, 0.05, 1.3])):
        out, misplaced = mirror_misplaced_underarms(
            {**good, "fp6": wrong}, sides, perineum, neck, left, 0.15
        )
        assert not misplaced
        assert np.allclose(out["fp6"], [-0.18, 0.02, 1.3])
        assert np.array_equal(out["fp3"], good["fp3"])
    # with both misplaced there is nothing to mirror
    both = {"fp3": np.array([0.2, 0, 0.6]), "fp6": np.array([-0.2, 0, 0.6])}
    out, misplaced = mirror_misplaced_underarms(both, sides, perineum, neck, left, 0.15)
    assert all(np.array_equal(out[k], both[k]) for k in both)
    assert misplaced == {"fp3", "fp6"}


def test_a_bulge_as_thick_as_the_head_is_no_hand(t_pose):
    points, graph = t_pose
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    head, feet = near([0, 0, 1.8]), [near([-0.12, 0, 0]), near([0.12, 0, 0])]
    hands = [near([-0.8, 0, 1.4]), near([0.8, 0, 1.4])]
    # the seat of the torso, found at more diffusion times than the hands
    bulge = near([0, -0.2, 0.95])
    candidates = np.array([head, *feet, *hands, bulge])
    persistence = np.array([1.0, 1.0, 1.0, 0.25, 0.25, 0.5])
    roles, tips, _, _ = choose_body_tips(points, graph, candidates, persistence, UP)
    assert sorted(tips[list(roles["hands"])]) == sorted(hands)
    assert tips[roles["head"]] == head


def _bent_at(body, xyz):
    points, graph = body
    tip = int(np.argmin(np.linalg.norm(points - np.asarray(xyz), axis=1)))
    d_head = geodesic_distances(graph, int(np.argmax(points[:, 2])))
    return bent_tip(graph, geodesic_distances(graph, tip), d_head)


def test_an_elbow_held_out_is_bent_and_the_ends_of_the_limbs_are_not(hands_on_hips, t_pose):
    head_and_feet = [[0, 0, 1.8], [-0.12, 0, 0], [0.12, 0, 0]]
    for xyz in head_and_feet + [[-0.17, 0, 0.98], [0.17, 0, 0.98]]:  # hands on the hips
        assert not _bent_at(hands_on_hips, xyz), xyz
    for xyz in head_and_feet + [[-0.8, 0, 1.4], [0.8, 0, 1.4]]:  # hands held out
        assert not _bent_at(t_pose, xyz), xyz
    for elbow in ([-0.47, 0, 1.18], [0.47, 0, 1.18]):
        assert _bent_at(hands_on_hips, elbow), elbow
    # held hands part into two forearms too, but both lead back to the head
    points = _working_set(HANDS_HELD, 6)
    held = (points, geodesic_graph(points))
    assert not _bent_at(held, [0.0, -0.33, 0.98])
    assert _bent_at(held, [-0.28, -0.06, 1.1])


def test_elbows_held_out_found_at_more_diffusion_times_are_no_hands(hands_on_hips):
    # the elbows of hands on the hips stick out, and HKS finds them at more
    # diffusion times than the hands; they were taken for the hands
    points, graph = hands_on_hips
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    head, feet = near([0, 0, 1.8]), [near([-0.12, 0, 0]), near([0.12, 0, 0])]
    elbows = [near([-0.47, 0, 1.18]), near([0.47, 0, 1.18])]
    hands = [near([-0.17, 0, 0.98]), near([0.17, 0, 0.98])]
    candidates = np.array([head, *feet, *elbows, *hands])
    persistence = np.array([1.0, 1.0, 1.0, 0.625, 0.625, 0.25, 0.25])
    roles, tips, _, _ = choose_body_tips(points, graph, candidates, persistence, UP)
    assert sorted(tips[list(roles["hands"])]) == sorted(hands)
    # with no other candidates left, the bends are taken all the same
    roles, tips, _, _ = choose_body_tips(points, graph, candidates[:5], persistence[:5], UP)
    assert sorted(tips[list(roles["hands"])]) == sorted(elbows)


def test_tips_chosen_from_given_distances_are_those_chosen_from_the_graph(t_pose):
    points, graph = t_pose
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    candidates = np.array(
        [
            near(xyz)
            for xyz in ([0, 0, 1.8], [-0.12, 0, 0], [0.12, 0, 0], [-0.8, 0, 1.4], [0.8, 0, 1.4])
        ]
    )
    persistence = np.ones(5)
    own = choose_body_tips(points, graph, candidates, persistence, UP)
    given = choose_body_tips(
        points, graph, candidates, persistence, UP, distances=geodesic_distances(graph, candidates)
    )
    assert own[0] == given[0] and np.array_equal(own[1], given[1])
    assert np.array_equal(own[2], given[2]) and own[3] == given[3]


def test_a_raised_hand_above_the_head_leaves_it_the_head_not_a_thicker_seat():
    # a heavy body with its left arm raised: the hand is the highest
    # candidate and slim, and the seat of the torso is thicker than the
    # head; the seat was named the head, and the head a hand
    raised = SEGMENTS[:6] + [((0.18, 0, 1.4), (0.35, 0, 2.05), 0.045)]
    points = _working_set(raised + [((0, 0, 0.95), (0, -0.25, 0.9), 0.13)], 4)
    graph = geodesic_graph(points)
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    head, feet = near([0, 0, 1.8]), [near([-0.12, 0, 0]), near([0.12, 0, 0])]
    hands, seat = [near([-0.8, 0, 1.4]), near([0.36, 0, 2.1])], near([0, -0.4, 0.9])
    candidates = np.array([head, *feet, *hands, seat])
    persistence = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 0.5])
    roles, tips, _, _ = choose_body_tips(points, graph, candidates, persistence, UP)
    assert tips[roles["head"]] == head
    assert sorted(tips[list(roles["hands"])]) == sorted(hands)


def test_a_shoulder_near_the_head_is_no_hand(t_pose):
    # a seated person's hand resting on the thigh, found at 2 of 8 diffusion
    # times, lost to the shoulder, found at 3; a heavy body's shoulder can
    # measure nearly as thick as the head (the thickness rule is off here),
    # and the front of the shoulder is off the way from the head to the hand
    points, graph = t_pose
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    head, feet = near([0, 0, 1.8]), [near([-0.12, 0, 0]), near([0.12, 0, 0])]
    hands, shoulder = [near([-0.8, 0, 1.4]), near([0.8, 0, 1.4])], near([0.075, -0.13, 1.45])
    candidates = np.array([head, *feet, *hands, shoulder])
    persistence = np.array([1.0, 1.0, 1.0, 1.0, 0.25, 0.375])
    roles, tips, d, _ = choose_body_tips(
        points, graph, candidates, persistence, UP, max_hand_thickness=np.inf
    )
    assert sorted(tips[list(roles["hands"])]) == sorted(hands)
    # the shoulder is within a third of the way from the head to the feet
    to_feet = np.mean(d[roles["head"]][feet])
    assert d[roles["head"]][shoulder] < to_feet / 3 < d[roles["head"]][hands].min()


def test_an_elbow_on_the_way_to_its_hand_is_no_hand(t_pose):
    # HKS found the right elbow at more diffusion times than the right hand
    # (a hand resting on the thigh): the elbow lies on the way to the hand
    # (the thickness rule is off: the stick arm's elbow is as thick as a band)
    points, graph = t_pose
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    head, feet = near([0, 0, 1.8]), [near([-0.12, 0, 0]), near([0.12, 0, 0])]
    hands, elbow = [near([-0.8, 0, 1.4]), near([0.8, 0, 1.4])], near([0.5, 0, 1.4])
    candidates = np.array([head, *feet, *hands, elbow])
    persistence = np.array([1.0, 1.0, 1.0, 0.75, 0.25, 0.5])
    roles, tips, _, _ = choose_body_tips(
        points, graph, candidates, persistence, UP, max_hand_thickness=np.inf
    )
    assert sorted(tips[list(roles["hands"])]) == sorted(hands)


def test_crossed_forearms_run_to_their_own_elbow_s_side():
    points = _working_set(ARMS_CROSSED, 5)
    graph = geodesic_graph(points)
    neck, left = np.array([0, 0, 1.45]), np.array([1.0, 0, 0])
    for hand, own in (((-0.25, -0.22, 1.2), 1), ((0.25, -0.3, 1.245), -1)):
        tip = int(np.argmin(np.linalg.norm(points - hand, axis=1)))
        d_hand = geodesic_distances(graph, tip)
        # the hand's rings spill across the crossing: its root lies on the
        # other side of the body from its own shoulder
        root = limb_profile(points, d_hand, tip, "arm").root_centre
        assert own * (root @ left) < 0, (own, root)
        assert forearm_side(points, graph, d_hand, tip, 0.43, neck, left) == own
        # no ring that far from the hand: no side
        assert forearm_side(points, graph, d_hand, tip, 5.0, neck, left) == 0


def test_free_forearms_run_to_their_own_side(t_pose):
    points, graph = t_pose
    neck, left = np.array([0, 0, 1.45]), np.array([1.0, 0, 0])
    for hand, own in (((0.79, 0, 1.4), 1), ((-0.79, 0, 1.4), -1)):
        tip = int(np.argmin(np.linalg.norm(points - hand, axis=1)))
        d_hand = geodesic_distances(graph, tip)
        assert forearm_side(points, graph, d_hand, tip, 0.3, neck, left) == own


def test_two_slim_candidates_on_one_hand_leave_the_other_to_a_thick_one(t_pose):
    # HKS found the left hand twice (fingertips and wrist) and the right one
    # not at all: the slim candidates make one hand; with the thickness rule
    # off (the last resort), a thicker one makes the other
    points, graph = t_pose
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    head, feet = near([0, 0, 1.8]), [near([-0.12, 0, 0]), near([0.12, 0, 0])]
    fingertips, wrist = near([0.8, 0, 1.4]), near([0.7, 0, 1.44])
    shoulder = near([-0.25, 0, 1.48])
    candidates = np.array([head, *feet, fingertips, wrist, shoulder])
    persistence = np.array([1.0, 1.0, 1.0, 0.5, 0.5, 0.5])
    with pytest.raises(ValueError):
        choose_body_tips(points, graph, candidates, persistence, UP)
    roles, tips, _, _ = choose_body_tips(
        points, graph, candidates, persistence, UP, max_hand_thickness=np.inf
    )
    assert sorted(tips[list(roles["hands"])]) == sorted([fingertips, shoulder])


def _held_hand_check(points, graph, tip, other, reach):
    """``held_hand_elbow`` for the stick people: neck at 1.45 m, left along +x."""
    d_head = geodesic_distances(graph, int(np.argmax(points[:, 2])))
    d_hand = geodesic_distances(graph, tip)
    neck, left = np.array([0.0, 0, 1.45]), np.array([1.0, 0, 0])
    return held_hand_elbow(points, d_hand, d_head, tip, other, reach, neck, left)


def test_the_elbow_taken_for_a_held_hand_is_one_forearm_from_the_hands():
    points = _working_set(HANDS_HELD, 6)
    graph = geodesic_graph(points)
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    tip, right_elbow = near([0.05, -0.33, 0.98]), near([-0.28, -0.06, 1.1])
    # the right hand touches the left: one tip for both, and the right
    # elbow (its outside) was the next tip farthest from the head; the
    # landmark is the joint inside it
    elbow = _held_hand_check(points, graph, tip, right_elbow, 0.42)
    assert np.linalg.norm(elbow - [-0.24, -0.05, 1.12]) < 0.04, elbow
    # the right hand itself is no elbow: beside the left, as far from the head
    assert _held_hand_check(points, graph, tip, near([-0.05, -0.33, 0.98]), 0.42) is None
    # nor is the elbow held at a forearm the body does not have
    assert _held_hand_check(points, graph, tip, right_elbow, 0.25) is None


def test_hands_on_the_hips_or_crossed_arms_are_no_held_hands(hands_on_hips):
    points, graph = hands_on_hips
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    # as far from the head as each other
    assert (
        _held_hand_check(points, graph, near([0.19, 0, 1.03]), near([-0.19, 0, 1.03]), 0.3) is None
    )
    points = _working_set(ARMS_CROSSED, 5)
    graph = geodesic_graph(points)
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    low, high = near([-0.2, -0.22, 1.2]), near([0.2, -0.3, 1.24])
    # one hand on each upper arm, as far out as the elbows (the higher
    # hand is nearer the head only by 4 cm)
    for reach in (0.1, 0.2, 0.3, 0.4):
        assert _held_hand_check(points, graph, low, high, reach) is None, reach


def test_persistent_hands_win_over_a_knee_farther_from_the_head():
    # a squat's knee lies farther from the head than the hands, and is about
    # as slim; it is found at fewer diffusion times than a free hand
    legs = []
    for x in (-0.1, 0.1):  # thighs forward, shanks down
        legs += [((x, 0, 0.9), (1.2 * x, -0.4, 0.8), 0.055)]
        legs += [((1.2 * x, -0.4, 0.8), (1.2 * x, -0.3, 0.08), 0.045)]
    points = _working_set(SEGMENTS[:3] + legs + SEGMENTS[5:], 8)
    graph = geodesic_graph(points)
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    head, feet = near([0, 0, 1.8]), [near([-0.12, -0.3, 0]), near([0.12, -0.3, 0])]
    hands, knee = [near([-0.8, 0, 1.4]), near([0.8, 0, 1.4])], near([0.12, -0.47, 0.83])
    candidates = np.array([head, *feet, *hands, knee])
    persistence = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 0.5])
    roles, tips, _, _ = choose_body_tips(points, graph, candidates, persistence, UP)
    assert sorted(tips[list(roles["hands"])]) == sorted(hands)


def test_the_head_stands_over_the_feet_only_under_the_true_up(t_pose):
    points, graph = t_pose
    near = lambda xyz: int(np.argmin(np.linalg.norm(points - xyz, axis=1)))  # noqa: E731
    tips = [near([0, 0, 1.8]), near([-0.8, 0, 1.4]), near([0.8, 0, 1.4])]
    tips += [near([-0.12, 0, 0]), near([0.12, 0, 0])]
    candidates, persistence = np.array(tips), np.ones(5)
    for up, upright in (("z", True), ("x", False), ("y", False)):
        # the same body seen with another input axis as up (heights along it)
        frame = points[:, ["xyz".index(a) for a in {"z": "xyz", "x": "yzx", "y": "zxy"}[up]]]
        roles, chosen, _, _ = choose_body_tips(frame, graph, candidates, persistence, UP)
        cosine = head_over_feet(frame, chosen[roles["head"]], chosen[list(roles["feet"])], UP)
        assert (cosine > 0.95) if upright else (cosine < 0.85), up


def test_head_over_feet_is_the_cosine_of_the_lean():
    points = np.array([[0.0, 0, 1.7], [-0.1, 0, 0], [0.1, 0, 0], [1.0, 0, 1.0]])
    assert head_over_feet(points, 0, [1, 2], UP) == pytest.approx(1.0)
    assert head_over_feet(points, 3, [1, 2], UP) == pytest.approx(np.sqrt(0.5))
    assert head_over_feet(points, 0, [0, 0], UP) == 0.0


def test_usual_underarms_stand_by_proportion_either_side_of_the_torso_axis():
    perineum, neck = np.array([0.0, 0.0, 0.9]), np.array([0.0, 0.0, 1.5])
    # a "left" that leans along the axis still gives a level offset
    usual = usual_underarms(perineum, neck, np.array([0.8, 0.0, 0.6]))
    assert np.allclose(usual[1], [0.132, 0.0, 1.32])
    assert np.allclose(usual[-1], [-0.132, 0.0, 1.32])


def test_a_hanging_arm_s_underarm_far_from_its_usual_place_is_taken_there():
    perineum, neck = np.array([0.0, 0.0, 0.9]), np.array([0.0, 0.0, 1.5])
    usual = np.array([0.15, 0.0, 1.32])
    high = np.array([0.2, 0.0, 1.45])  # 0.14 m off: more than 0.1 of the 0.6 m torso
    hanging = np.array([0.22, 0.0, 1.05])  # the elbow 0.4 m below, 0.02 out
    assert np.allclose(hanging_underarm(high, hanging, usual, perineum, neck), usual)
    # near the usual place, it is kept
    near = np.array([0.17, 0.0, 1.36])
    assert hanging_underarm(near, hanging, usual, perineum, neck) is None
    # and an arm held out (T-pose: the armhole at the shoulder's top) or
    # slanting down in A-pose (35 degrees) keeps its own
    level = np.array([0.5, 0.0, 1.45])
    a_pose = high + 0.3 * np.array([np.cos(np.radians(35)), 0.0, -np.sin(np.radians(35))])
    for elbow in (level, a_pose):
        assert hanging_underarm(high, elbow, usual, perineum, neck) is None


def test_a_root_ring_of_one_node_is_its_own_underarm():
    points, _ = _armpit_corner()
    tree = cKDTree(points)
    for ring in (np.array([5]), np.array([5, 900])):
        node = ring_underarm(points, tree, ring, np.array([-0.15, 0, 1.4]), UP)
        assert node in ring
