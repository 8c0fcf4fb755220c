"""Geodesic peeling (eq. 14) on a hand-built stick figure with known answers."""

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse import csgraph

from pcseg.peel import anchor_ring, detour, fill_unlabelled, peel, peel_parts

STEP = 0.01


def stick_figure():
    """Polylines of nodes 1 cm apart: spine + head, shoulders + arms, hips + legs.

    Returns points (w, 3), a chain graph, landmark nodes, head top node and the
    expected part of every node.
    """
    pts, expected, edges = [], [], []
    index = {}

    def node(xyz, part):
        key = tuple(np.round(xyz, 4))
        if key in index:
            return index[key]
        index[key] = len(pts)
        pts.append(np.asarray(xyz, float))
        expected.append(part)
        return index[key]

    def chain(a, b, part_of):
        a, b = np.asarray(a, float), np.asarray(b, float)
        n = int(round(np.linalg.norm(b - a) / STEP))
        prev = None
        for i in range(n + 1):
            xyz = a + (b - a) * i / n
            cur = node(xyz, part_of(xyz))
            if prev is not None:
                edges.append((prev, cur))
            prev = cur

    z_sh = 1.40
    # spine from the perineum (z 0.9) up to the top of the head (1.75)
    chain(
        (0, 0, 0.9),
        (0, 0, 1.75),
        lambda p: 9 if p[2] < 1.1 - 1e-9 else (10 if p[2] <= 1.45 + 1e-9 else 11),
    )
    for sx, lower, upper in ((1, 1, 2), (-1, 3, 4)):
        chain((0, 0, z_sh), (0.2 * sx, 0, z_sh), lambda p: 10)  # shoulder girdle
        chain(
            (0.2 * sx, 0, z_sh),
            (0.9 * sx, 0, z_sh),
            lambda p, lo=lower, up=upper: (
                10 if abs(p[0]) <= 0.2 + 1e-9 else (up if abs(p[0]) <= 0.55 + 1e-9 else lo)
            ),
        )
    for sx, lower, thigh in ((1, 5, 6), (-1, 7, 8)):
        chain((0, 0, 0.9), (0.1 * sx, 0, 0.9), lambda p, t=thigh: 9 if abs(p[0]) < 1e-9 else t)
        chain(
            (0.1 * sx, 0, 0.9),
            (0.1 * sx, 0, 0.0),
            lambda p, lo=lower, t=thigh: t if p[2] >= 0.45 - 1e-9 else lo,
        )
    points = np.array(pts)
    e = np.array(edges)
    w = np.linalg.norm(points[e[:, 0]] - points[e[:, 1]], axis=1)
    graph = sparse.coo_matrix((w, (e[:, 0], e[:, 1])), shape=(len(points),) * 2).tocsr()
    graph = graph.maximum(graph.T).tocsr()
    at = lambda xyz: index[tuple(np.round(np.asarray(xyz, float), 4))]  # noqa: E731
    landmarks = {
        "fp1": (0.9, 0, z_sh),
        "fp2": (0.55, 0, z_sh),
        "fp3": (0.2, 0, z_sh),
        "fp4": (-0.9, 0, z_sh),
        "fp5": (-0.55, 0, z_sh),
        "fp6": (-0.2, 0, z_sh),
        "fp7": (0.1, 0, 0.0),
        "fp8": (0.1, 0, 0.45),
        "fp9": (-0.1, 0, 0.0),
        "fp10": (-0.1, 0, 0.45),
        "fp11": (0, 0, 0.9),
        "fp12": (0, 0, 1.1),
        "fp13": (0, 0, 1.45),
    }
    rings = {k: np.array([at(v)]) for k, v in landmarks.items()}
    return points, graph, rings, np.array([at((0, 0, 1.75))]), np.array(expected)


def test_peeling_follows_table_2_on_a_stick_figure():
    points, graph, rings, head_top, expected = stick_figure()
    labels = peel(graph, rings, head_top)
    # boundary nodes sit exactly at eq. 14's radius: the strict '<' leaves them
    # to the next part in the order, which is the part named second in Table 2
    mismatch = np.flatnonzero(labels != expected)
    landmark_nodes = {int(r[0]) for r in rings.values()}
    assert set(mismatch.tolist()) <= landmark_nodes
    assert np.all(labels > 0), "every body node gets exactly one part"
    assert set(np.unique(labels)) == set(range(1, 12))


def test_order_matters_the_lower_arm_is_cut_first():
    points, graph, rings, head_top, _ = stick_figure()
    labels = peel(graph, rings, head_top)
    hand, elbow = rings["fp1"][0], rings["fp2"][0]
    assert labels[hand] == 1
    # the elbow node is at exactly geod(fp1, fp2): not in part 1, so in part 2
    assert labels[elbow] == 2


def test_dead_nodes_stay_background():
    points, graph, rings, head_top, expected = stick_figure()
    alive = np.ones(len(points), bool)
    alive[::7] = False
    labels = peel(graph, rings, head_top, alive=alive)
    assert np.all(labels[~alive] == 0)


def test_a_peeled_part_cannot_carry_distances_across():
    """Join the two hands (hands held together): the right arm must not be eaten by part 1."""
    points, graph, rings, head_top, expected = stick_figure()
    g = graph.tolil()
    a, b = rings["fp1"][0], rings["fp4"][0]
    g[a, b] = g[b, a] = 0.01  # in contact
    labels = peel(g.tocsr(), rings, head_top)
    right_arm = np.flatnonzero(np.isin(expected, (3, 4)))
    assert np.count_nonzero(labels[right_arm] == 1) <= 1  # only the contact node can go
    assert np.mean(labels[right_arm] == expected[right_arm]) > 0.95


def test_anchor_ring_of_an_interior_point_is_the_surrounding_circle():
    theta = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    z = np.repeat(np.arange(-5, 6) * 0.01, 64)
    circle = np.column_stack(
        [0.05 * np.cos(np.tile(theta, 11)), 0.05 * np.sin(np.tile(theta, 11)), z]
    )
    ring = anchor_ring(circle, np.zeros(3))
    # the whole circle through the point, and a thin band around it, nothing far
    assert set(np.flatnonzero(circle[:, 2] == 0.0)) <= set(ring.tolist())
    assert np.abs(circle[ring, 2]).max() <= 0.05 * np.sqrt((1.25**2) - 1) + 1e-9
    on_surface = anchor_ring(circle, circle[5])
    assert on_surface.tolist() == [5]


def test_fill_unlabelled_takes_the_neighbours_label():
    points = np.column_stack([np.arange(10.0), np.zeros(10), np.zeros(10)])
    labels = np.array([1, 1, 1, 0, 0, 0, 0, 2, 2, 2])
    filled = fill_unlabelled(points, labels, k=1)
    assert filled.tolist() == [1, 1, 1, 1, 1, 2, 2, 2, 2, 2] or filled.tolist() == [
        1,
        1,
        1,
        1,
        2,
        2,
        2,
        2,
        2,
        2,
    ]
    assert np.all(filled > 0)
    alive = np.ones(10, bool)
    alive[4] = False
    assert fill_unlabelled(points, labels, alive=alive, k=1)[4] == 0


def test_torso_sections_cut_at_the_waist_and_neck_planes():
    from pcseg.peel import split_torso_by_sections

    z = np.linspace(0.8, 1.8, 101)
    points = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    labels = np.zeros(len(z), dtype=np.int64)
    remaining = np.ones(len(z), dtype=bool)
    remaining[:5] = False  # already peeled (a thigh, say)
    labels[:5] = 6
    split_torso_by_sections(
        points,
        labels,
        remaining,
        waist=np.array([0, 0, 1.0]),
        neck=np.array([0, 0, 1.5]),
        perineum=np.array([0, 0, 0.8]),
        head_top=np.array([0, 0, 1.8]),
    )
    assert not remaining.any()
    assert np.all(labels[:5] == 6)
    assert np.all(labels[5:][z[5:] < 1.0] == 9)
    assert np.all(labels[(z >= 1.0) & (z <= 1.5)] == 10)
    assert np.all(labels[z > 1.5 + 1e-9] == 11)


def test_a_shoulder_above_the_neck_plane_is_not_head():
    from pcseg.peel import split_torso_by_sections

    # the head tilts: the neck plane rises over one shoulder
    neck, head_top = np.array([0, 0, 1.5]), np.array([0.1, 0, 1.78])
    points = np.array([[0.05, 0, 1.7], [0.0, 0, 1.55], [0.2, 0, 1.47], [-0.2, 0, 1.45]])
    labels = np.zeros(len(points), dtype=np.int64)
    split_torso_by_sections(
        points,
        labels,
        np.ones(len(points), bool),
        waist=np.array([0, 0, 1.0]),
        neck=neck,
        perineum=np.array([0, 0, 0.8]),
        head_top=head_top,
    )
    up_neck = (head_top - neck) / np.linalg.norm(head_top - neck)
    assert (points[2] - neck) @ up_neck > 0  # one shoulder is above the plane
    assert labels.tolist() == [11, 11, 0, 10]


def test_a_confined_part_takes_only_its_allowed_nodes():
    """A hand resting on the torso: with the torso forbidden, part 1 stays on the arm."""
    points, graph, rings, head_top, expected = stick_figure()
    g = graph.tolil()
    torso = np.flatnonzero(expected == 10)
    hand = rings["fp1"][0]
    g[hand, torso[0]] = g[torso[0], hand] = 0.01  # the contact
    labels = np.zeros(len(points), dtype=np.int64)
    remaining = np.ones(len(points), bool)
    free = labels.copy()
    peel_parts(g.tocsr(), rings, (1,), free, remaining.copy(), head_top)
    assert np.any(free[torso] == 1)  # unconfined, eq. 14 spills across the contact
    allowed = expected != 10
    peel_parts(g.tocsr(), rings, (1,), labels, remaining, head_top, confine={1: allowed})
    assert not np.any(labels[torso] == 1)
    assert np.array_equal(labels[allowed] == 1, free[allowed] == 1)
    assert not np.any(remaining[labels == 1])


def test_a_tip_peeled_with_its_limb_no_longer_bounds_the_next_limb():
    """Long shanks: once the left leg is gone, its foot must not cut the right lower leg short."""
    points, graph, rings, head_top, _ = stick_figure()
    at = {tuple(np.round(p, 4)): i for i, p in enumerate(points)}
    for key, x in (("fp8", 0.1), ("fp10", -0.1)):  # knees at 2/3 of the leg
        rings[key] = np.array([at[(x, 0.0, 0.6)]])
    labels = peel(graph, rings, head_top)
    for x, lower, thigh in ((0.1, 5, 6), (-0.1, 7, 8)):
        leg = np.flatnonzero(np.isclose(points[:, 0], x) & (points[:, 2] < 0.9 - 1e-9))
        below = leg[points[leg, 2] < 0.6 - 1e-9]
        above = leg[points[leg, 2] > 0.6 + 1e-9]
        assert np.all(labels[below] == lower), x
        assert np.all(labels[above] == thigh), x


def _torso_grid():
    """Points on a vertical grid across a torso 0.7 m long (perineum 0.8, neck 1.5)."""
    x, z = np.meshgrid(np.linspace(-0.3, 0.3, 13), np.linspace(0.8, 1.6, 17))
    points = np.column_stack([x.ravel(), np.zeros(x.size), z.ravel()])
    return points, np.zeros(len(points), dtype=np.int64), np.ones(len(points), dtype=bool)


ARMHOLE_FRAME = dict(
    perineum=np.array([0, 0, 0.8]),
    neck=np.array([0, 0, 1.5]),
    left=np.array([1.0, 0, 0]),
)


def test_beyond_the_armhole_above_the_underarm_is_upper_arm():
    from pcseg.peel import claim_beyond_armholes

    points, labels, remaining = _torso_grid()
    labels[:3], remaining[:3] = 6, False  # peeled before: not claimable
    underarms = {2: (np.array([0.2, 0, 1.3]), 1), 4: (np.array([-0.15, 0, 1.35]), -1)}
    claim_beyond_armholes(points, labels, remaining, underarms, **ARMHOLE_FRAME)
    x, z = points[:, 0], points[:, 2]
    left_arm = (x > 0.2 + 1e-9) & (z > 1.3 + 1e-9)
    right_arm = (x < -0.15 - 1e-9) & (z > 1.35 + 1e-9)
    assert left_arm.any() and right_arm.any()
    assert np.array_equal(labels == 2, left_arm)
    assert np.array_equal(labels == 4, right_arm)
    assert np.array_equal(remaining, ~(left_arm | right_arm) & (labels != 6))
    assert np.all(labels[:3] == 6)


def test_an_underarm_off_the_torso_side_takes_the_mirrored_plane():
    from pcseg.peel import claim_beyond_armholes

    points, labels, remaining = _torso_grid()
    # the right underarm slid down onto the belly; the left one is at the side
    underarms = {2: (np.array([0.2, 0, 1.3]), 1), 4: (np.array([-0.02, 0, 1.05]), -1)}
    claim_beyond_armholes(points, labels, remaining, underarms, **ARMHOLE_FRAME)
    x, z = points[:, 0], points[:, 2]
    # the mirrored plane, above the underarm
    assert np.array_equal(labels == 4, (x < -0.2 - 1e-9) & (z > 1.05 + 1e-9))


def test_no_armhole_plane_without_an_underarm_at_the_side():
    from pcseg.peel import claim_beyond_armholes

    points, labels, remaining = _torso_grid()
    underarms = {2: (np.array([0.05, 0, 1.3]), 1), 4: (np.array([-0.02, 0, 0.9]), -1)}
    claim_beyond_armholes(points, labels, remaining, underarms, **ARMHOLE_FRAME)
    assert not labels.any() and remaining.all()


def test_the_thigh_top_plane_rises_to_the_front_and_the_hips_side():
    from pcseg.peel import THIGH_TOP_OFFSET, THIGH_TOP_TILT, thigh_top_plane

    root, radius = np.array([0.1, 0.0, 0.9]), 0.08
    # z up the torso, the person faces +y, this thigh is on the +x side;
    # front and outward need not be normal to the axis
    point, normal = thigh_top_plane(
        root, radius, np.array([0, 0, 2.0]), np.array([0, 1.0, 0.3]), np.array([1.0, 0, -0.2])
    )
    assert np.allclose(point, root + [0, 0, THIGH_TOP_OFFSET * radius])
    assert np.isclose(np.linalg.norm(normal), 1.0)
    assert np.isclose(np.arctan2(-normal[1], normal[2]), THIGH_TOP_TILT)  # leans back
    assert np.isclose(np.arctan2(-normal[0], normal[2]), THIGH_TOP_TILT)  # and in
    # at the plane point's height, the front and the hip's side are below
    # it (thigh), the back and the crotch's side above it (torso)
    for offset, thigh in (([0, 0.1, 0], True), ([0.1, 0, 0], True), ([0, -0.1, 0], False)):
        assert (np.asarray(offset) @ normal < 0) == thigh
    assert np.array([-0.1, 0, 0]) @ normal > 0
    # a front along the axis (a frame gone wrong) leans it only inwards
    _, normal = thigh_top_plane(
        root, radius, np.array([0, 0, 1.0]), np.array([0, 0, 1.0]), [1, 0, 0]
    )
    assert np.isfinite(normal).all() and np.isclose(
        np.arctan2(-normal[0], normal[2]), THIGH_TOP_TILT
    )


def test_cutting_a_thigh_top_moves_nodes_both_ways_inside_the_region_only():
    from pcseg.peel import cut_thigh_top

    rng = np.random.default_rng(4)
    points = rng.uniform([-0.2, -0.2, 0.7], [0.2, 0.2, 1.1], (2000, 3))
    labels = np.where(points[:, 2] < 0.9, 6, 0)  # a flat cut at the foot's ring
    labels[:50] = 2  # an arm resting there: not the thigh's, not remaining
    remaining = labels == 0
    region = np.linalg.norm(points - [0, 0, 0.9], axis=1) < 0.15
    plane = (np.array([0, 0, 0.9]), np.array([0, -0.5, 1.0]) / np.sqrt(1.25))
    before = labels.copy()
    cut_thigh_top(points, labels, remaining, 6, plane, region)
    below = (points - plane[0]) @ plane[1] < 0
    inside = region & (before != 2)
    assert np.array_equal(labels[inside] == 6, below[inside])
    assert np.array_equal(remaining[inside], ~below[inside])
    assert np.array_equal(labels[~region], before[~region])  # outside: untouched
    assert np.array_equal(labels[:50], before[:50])
    moved_up = inside & below & (before == 0)
    moved_down = inside & ~below & (before == 6)
    assert moved_up.sum() > 20 and moved_down.sum() > 20  # both ways, as the premise
    assert not (remaining & (labels != 0)).any()


def test_a_bent_limb_is_split_through_its_joint():
    from pcseg.peel import split_limb_at_joint

    # a knee bent at 90 degrees: shank up the z axis, thigh along x
    rng = np.random.default_rng(0)
    shank = np.column_stack(
        [rng.uniform(-0.05, 0.05, 300), np.zeros(300), rng.uniform(0, 0.4, 300)]
    )
    thigh = np.column_stack([rng.uniform(0, 0.4, 300), np.zeros(300), rng.uniform(0.35, 0.45, 300)])
    points = np.vstack([shank, thigh, [[0.0, 0.0, 1.0]]])
    labels = np.r_[np.where(points[:600, 2] < 0.3, 5, 6), 10]  # a leaning cut, and torso
    knee = np.array([0.0, 0, 0.4])
    split_limb_at_joint(
        points, labels, (5, 6), (np.array([0, 0, 0.2]), knee, np.array([0.4, 0, 0.4]))
    )
    rel = points[:600] - knee
    # the bisector plane through the knee: shank below it, thigh beyond it
    on_shank = rel[:, 0] + rel[:, 2] < 0
    assert np.array_equal(labels[:600] == 5, on_shank)
    assert np.array_equal(labels[:600] == 6, ~on_shank)
    assert labels[600] == 10  # other parts are left alone


def test_a_thigh_kept_to_its_tube_gives_back_the_flesh_it_spilled_onto():
    from pcseg.peel import keep_to_tube

    rng = np.random.default_rng(0)
    # a thigh 6 cm round a bone from z = 0 to 0.4, and a belly 20 cm off it
    # that the thigh's ball took across a contact
    angle, z = rng.uniform(0, 2 * np.pi, 400), rng.uniform(0, 0.4, 400)
    thigh = np.column_stack([0.06 * np.cos(angle), 0.06 * np.sin(angle), z])
    belly = rng.normal([0.2, 0.0, 0.3], 0.02, (60, 3))
    other = np.array([[0.0, 0.3, 0.2]])
    points = np.vstack([thigh, belly, other])
    labels = np.array([6] * 460 + [8])
    remaining = np.zeros(461, dtype=bool)
    keep_to_tube(points, labels, remaining, 6, (np.zeros(3), np.array([0.0, 0.0, 0.4])), 1.5)
    assert (labels[:400] == 6).all() and not remaining[:400].any()
    assert (labels[400:460] == 0).all() and remaining[400:460].all()
    assert labels[460] == 8 and not remaining[460]  # another part is left alone


def test_the_detour_ellipse_keeps_the_forearm_and_leaves_the_touched_thigh():
    points, graph, rings, _, expected = stick_figure()
    # the left hand rests on the left thigh: one contact edge, 5 cm long
    hand = int(rings["fp1"][0])
    thigh = int(np.argmin(np.linalg.norm(points - [0.1, 0, 0.7], axis=1)))
    graph = graph.tolil()
    graph[hand, thigh] = graph[thigh, hand] = 0.05
    graph = graph.tocsr()
    inside = detour(graph, rings["fp1"], rings["fp2"]) <= 0.04
    forearm = expected == 1
    assert inside[forearm].all()
    # past the elbow only what half the slack reaches (there and back), and
    # nothing across the contact
    assert (inside & ~forearm).sum() <= 2
    assert not inside[expected == 6].any()
    # equation 14's ball round the hand, as far as the elbow, takes the thigh too
    d_hand = csgraph.dijkstra(graph, directed=False, indices=hand)
    ball = d_hand < d_hand[rings["fp2"][0]]
    assert ball[expected == 6].sum() > 20


def test_the_detour_between_cut_off_ends_is_infinite_everywhere():
    # two separate edges: 0-1 and 2-3
    graph = sparse.csr_matrix(([1.0, 1.0], ([0, 2], [1, 3])), shape=(4, 4))
    assert np.array_equal(detour(graph, np.array([0]), np.array([1])), [0, 0, np.inf, np.inf])
    assert np.all(np.isinf(detour(graph, np.array([0]), np.array([3]))))


def test_the_armhole_plane_leans_in_at_the_top_with_the_arm_held_out():
    from pcseg.peel import ARMHOLE_LEAN, armhole_side

    underarm = np.array([0.18, 0, 1.3])
    out = {**ARMHOLE_FRAME, "outward": np.array([1.0, 0, 0])}
    out.pop("left")
    level_elbow = underarm + np.array([0.3, 0, 0])
    points = np.array(
        [
            [0.20, 0, 1.30],  # just beyond, level with the underarm: arm
            [0.16, 0, 1.30],  # just inside: torso
            [0.16, 0, 1.42],  # the deltoid over the shoulder, inside the underarm
            [0.18, 0, 1.20],  # the side below the underarm
        ]
    )
    side = armhole_side(points, underarm, level_elbow, **out)
    assert side[0] > 0 > side[1]
    assert side[2] > 0 > side[3]
    # for a level arm the plane's normal rises ARMHOLE_LEAN[0] above the lateral
    assert np.arcsin((side[2] - side[1]) / 0.12) == pytest.approx(ARMHOLE_LEAN[0])


def test_the_armhole_plane_stands_upright_for_a_hanging_arm_and_caps_its_lean():
    from pcseg.peel import ARMHOLE_LEAN, MAX_ARMHOLE_LEAN, armhole_side

    underarm = np.array([0.18, 0, 1.3])
    out = {**ARMHOLE_FRAME, "outward": np.array([1.0, 0, 0])}
    out.pop("left")
    probe = np.array([underarm, underarm + [0, 0, 0.1]])
    for elbow, lean in (
        (underarm + [0, 0, -0.3], ARMHOLE_LEAN[0] - ARMHOLE_LEAN[1] * np.pi / 2),
        (underarm + [0, 0, 0.3], MAX_ARMHOLE_LEAN),  # raised: capped
    ):
        side = armhole_side(probe, underarm, elbow, **out)
        assert side[0] == pytest.approx(0.0)
        assert side[1] == pytest.approx(0.1 * np.sin(lean))


def test_the_armhole_cut_moves_nodes_both_ways_round_the_underarm_only():
    from pcseg.peel import ARMHOLE_REACH, armhole_side, cut_armhole

    grid = np.arange(-0.4, 0.41, 0.02)
    points = np.array([(x, 0.0, 1.3 + z) for x in grid for z in grid]) + [0.18, 0, 0]
    underarm, elbow = np.array([0.18, 0, 1.3]), np.array([0.48, 0, 1.3])
    frame = dict(perineum=ARMHOLE_FRAME["perineum"], neck=ARMHOLE_FRAME["neck"])
    # the upper arm as the vertical plane through the underarm had it, a
    # forearm node among it
    labels = np.where(points[:, 0] > 0.18, 2, 0)
    labels[np.argmin(np.linalg.norm(points - [0.3, 0, 1.3], axis=1))] = 1
    remaining = labels == 0
    before = labels.copy()
    cut_armhole(
        points, labels, remaining, 2, underarm, elbow, outward=np.array([1.0, 0, 0]), **frame
    )
    side = armhole_side(points, underarm, elbow, outward=np.array([1.0, 0, 0]), **frame)
    reach = ARMHOLE_REACH * 0.7
    zone = (np.linalg.norm(points - underarm, axis=1) < reach) & (points[:, 2] < 1.5)
    zone &= before != 1
    assert np.array_equal(labels[zone] == 2, side[zone] > 0)
    assert np.array_equal(remaining[zone], side[zone] <= 0)
    assert np.array_equal(labels[~zone], before[~zone])
    # both ways: torso taken over the shoulder, arm given back below it
    assert ((before == 0) & (labels == 2)).any() and ((before == 2) & (labels == 0)).any()


def test_a_lower_arm_claims_what_stands_off_the_torso_next_to_its_forearm():
    from pcseg.peel import claim_resting_forearms

    # node 0 is the left lower arm (part 1), node 7 the right's (part 3),
    # whose hand is raised above its underarm; the rest hang off them
    points = np.array(
        [
            [0.30, 0.00, 0.95],  # 0: lower arm 1
            [0.30, 0.02, 1.00],  # 1: off the torso, by the forearm: taken
            [0.30, 0.03, 0.98],  # 2: the torso's own surface: stays
            [0.30, 0.02, 1.20],  # 3: by the upper arm's bone: stays
            [0.30, 0.04, 0.95],  # 4: off the torso, but far round: stays
            [0.31, 0.00, 0.97],  # 5: already upper arm: stays
            [-0.30, 0.02, 1.55],  # 6: by a forearm above its underarm: stays
            [-0.30, 0.00, 1.55],  # 7: lower arm 3
        ]
    )
    edges = [(0, 1, None), (0, 2, None), (0, 3, None), (0, 4, 0.3), (0, 5, None), (7, 6, None)]
    rows, cols, lengths = [], [], []
    for a, b, length in edges:
        rows.append(a)
        cols.append(b)
        lengths.append(np.linalg.norm(points[a] - points[b]) if length is None else length)
    graph = sparse.csr_matrix((lengths, (rows, cols)), shape=(8, 8))
    graph = graph.maximum(graph.T)
    labels = np.array([1, 0, 0, 0, 0, 2, 0, 3])
    remaining = labels == 0
    off_torso = np.array([True, True, False, True, True, True, True, True])
    arms = {
        1: (np.array([0.3, 0, 0.9]), np.array([0.3, 0, 1.1]), np.array([0.3, 0, 1.3])),
        3: (np.array([-0.3, 0, 1.6]), np.array([-0.3, 0, 1.45]), np.array([-0.3, 0, 1.3])),
    }
    claim_resting_forearms(
        points, graph, labels, remaining, off_torso, arms, np.array([0, 0, 1.0]), 0.15
    )
    assert labels.tolist() == [1, 1, 0, 0, 0, 2, 0, 3]
    assert remaining.tolist() == [False, False, True, True, True, False, True, False]


def test_round_an_arm_s_root_what_stands_a_radius_off_the_torso_s_shell_is_arm():
    from pcseg.peel import claim_off_the_shell

    # the root ring's centre at the origin, the limb 5 cm thick; nodes 2 cm
    # (on the shell), 6 cm (off it) and 8 cm out (off it, but one already
    # labelled), one off the shell 20 cm away, and one where no shell is
    points = np.array([[0.02, 0, 0], [0.06, 0, 0], [0.08, 0, 0], [0.2, 0, 0], [0.0, 0.05, 0]])
    excess = np.array([0.0, 0.06, 0.08, 0.2, np.inf])
    labels = np.array([0, 0, 11, 0, 0])
    remaining = labels == 0
    up, centre = np.array([0, 0, 1.0]), np.zeros(3)
    hanging = np.array([0, 0, -0.3])
    claim_off_the_shell(points, labels, remaining, 2, centre, 0.05, hanging, up, excess)
    assert labels.tolist() == [0, 2, 11, 0, 0]
    assert remaining.tolist() == [True, False, False, True, True]
    # a raised arm claims nothing: its shoulder's top stands off the shell too
    labels, remaining = np.zeros(5, dtype=np.int64), np.ones(5, dtype=bool)
    raised = np.array([0.1, 0, 0.25])
    claim_off_the_shell(points, labels, remaining, 2, centre, 0.05, raised, up, excess)
    assert not labels.any() and remaining.all()


def test_held_hands_are_shared_by_side_round_their_tip():
    from pcseg.peel import split_held_hands

    # two hands side by side at the tip, the left one (x > 0) taken by the
    # right lower arm's ball; a node 0.3 m off and an upper arm node stay
    points = np.array(
        [
            [0.03, 0, 0],
            [0.06, 0, 0.02],
            [-0.03, 0, 0],
            [-0.06, 0, 0.01],
            [0.3, 0, 0],
            [0.0, 0, 0.05],
        ]
    )
    labels = np.array([3, 3, 3, 3, 3, 2])
    split_held_hands(points, labels, np.zeros(3), np.array([1.0, 0, 0]))
    assert labels.tolist() == [1, 1, 3, 3, 3, 2]


def _chain_graph(n):
    """A path graph of ``n`` nodes, 1 cm edges."""
    rows = np.arange(n - 1)
    edges = sparse.coo_matrix((np.full(n - 1, STEP), (rows, rows + 1)), shape=(n, n))
    return (edges + edges.T).tocsr()


def test_a_part_s_stray_piece_goes_to_the_part_round_it():
    from pcseg.peel import merge_stray_pieces

    # a chain: 10 nodes of torso (10) holding a crumb of 2 upper-arm nodes,
    # then the upper arm itself (8 nodes of 2), then a dead node
    labels = np.array([10] * 4 + [2, 2] + [10] * 4 + [2] * 8 + [0])
    merged = merge_stray_pieces(_chain_graph(len(labels)), labels)
    assert merged.tolist() == [10] * 10 + [2] * 8 + [0]
    assert labels[4] == 2  # the input is not written


def test_a_large_second_piece_is_kept_and_background_never_takes_or_gives():
    from pcseg.peel import merge_stray_pieces

    # the arm's second piece holds 4 of its 10 nodes (over a quarter): kept;
    # a crumb of foot (5) with only background beside it keeps its label
    labels = np.array([2] * 6 + [10] * 3 + [2] * 4 + [0, 0, 5, 0] + [5] * 5)
    graph = _chain_graph(len(labels))
    merged = merge_stray_pieces(graph, labels)
    assert merged.tolist() == labels.tolist()
    # allowed up to one half, the piece of 4 joins the torso, its one
    # labelled neighbour (background beside it has no vote)
    merged = merge_stray_pieces(graph, labels, max_share=0.5)
    assert merged[9:13].tolist() == [10] * 4
    assert merged[13:].tolist() == labels[13:].tolist()


def test_an_arm_resting_on_the_torso_and_the_torso_share_by_the_arm_s_own_tube():
    from pcseg.peel import share_by_own_tube

    rng = np.random.default_rng(1)
    # a hanging upper arm, 4 cm round an axis from the elbow (z 0.98) to the
    # shoulder (z 1.3), its flank (toward the torso, x < 0.2) labelled torso;
    # the torso's side 9 cm from the axis, a strip of it labelled arm
    angle, z = rng.uniform(0, 2 * np.pi, 600), rng.uniform(1.0, 1.3, 600)
    arm = np.column_stack([0.2 + 0.04 * np.cos(angle), 0.04 * np.sin(angle), z])
    side = np.column_stack(
        [np.full(300, 0.11), rng.uniform(-0.1, 0.1, 300), rng.uniform(0.9, 1.4, 300)]
    )
    points = np.vstack([arm, side])
    labels = np.array([2] * 600 + [10] * 300)
    flank = (np.cos(angle) < -0.8) & (z > 1.02)
    labels[:600][flank] = 10
    strip = (np.abs(side[:, 1]) < 0.03) & (side[:, 2] > 1.03) & (side[:, 2] < 1.25)
    labels[600:][strip] = 2
    out = share_by_own_tube(points, labels, 2, np.array([0.2, 0.0, 0.98]), (9, 10), 10)
    assert (out[:600] == 2).all()
    assert (out[600:] == 10).all()
    assert labels[:600][flank].max() == 10  # the input is not changed
    # below the elbow the torso is left alone
    low = np.array([[0.17, 0.0, 0.95]])
    out = share_by_own_tube(
        np.vstack([points, low]), np.append(labels, 10), 2, np.array([0.2, 0.0, 0.98]), (9, 10), 10
    )
    assert out[-1] == 10
