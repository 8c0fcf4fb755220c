"""Geodesic hierarchical peeling (the paper's §5.2, equation 14).

Parts are cut one after another, in the order of Table 2, from what remains of
the body. Part ``p``, bounded by landmarks ``a`` (distal) and ``b``
(proximal), is

    PS_p = { f in remaining : geod(f, a) < geod(a, b) }          (eq. 14)

with geodesics measured inside the remaining body, so that a part already
taken (a hand held in the other hand) cannot carry distances across. Joint
landmarks (elbow, knee, waist, neck) sit inside the body; they are represented
on the surface by their *anchor ring*, the surface points nearest to them, and
a geodesic to a joint is a geodesic to its ring. The head is what remains once
the upper torso is cut; the upper torso is cut as "not within the head's own
ball", the same equation anchored at the top of the head and the neck. One
guard goes beyond the paper: a part that starts at a hand or foot keeps to that
tip's geodesic Voronoi cell, so hands held together do not trade arms.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from .frame import elevation, perpendicular_unit
from .parts import BACKGROUND, PART_BOUNDING_LANDMARKS

log = logging.getLogger(__name__)

__all__ = [
    "anchor_ring",
    "detour",
    "armhole_side",
    "claim_beyond_armholes",
    "claim_off_the_shell",
    "split_held_hands",
    "cut_armhole",
    "cut_thigh_top",
    "thigh_top_plane",
    "split_limb_at_joint",
    "keep_to_tube",
    "share_by_own_tube",
    "peel",
    "peel_parts",
    "split_head",
    "split_torso_by_sections",
    "fill_unlabelled",
    "merge_stray_pieces",
    "LIMB_AND_TORSO_ORDER",
]

#: a part's piece cut off from its main piece, at most this share of the
#: part, goes to the part round it (the planes and tubes cutting the parts
#: leave such crumbs: a patch of chest labelled upper arm)
STRAY_PIECE_SHARE = 0.25

#: parts cut by eq. 14 before the head/upper-torso split, in Table 2 order.
LIMB_AND_TORSO_ORDER = (1, 2, 3, 4, 5, 6, 7, 8, 9)

#: the head's half-width (with ears) as a share of its neck-to-crown length:
#: about 0.35 on adults; shoulders are 0.6 and more out.
HEAD_HALF_WIDTH = 0.45

#: an underarm nearer the torso's axis than this share of the
#: perineum-to-neck length is not at the torso's side (it slid down a contact
#: onto the belly or the hands); adults' underarms are 0.2-0.3 out.
MIN_UNDERARM_OFFSET = 0.15

#: a straight thigh's top is cut by an oblique plane, not at a ring round
#: the limb: the groin crease rises from the crotch to the front of the hip
#: and the hip's side, and the gluteal fold lies low behind. The plane's
#: normal leans this far from the torso's axis both towards the back and
#: towards the midline. (Standing poses of the 44 development cases: the
#: plane that best parts the true thigh from the lower torso leans 32-36
#: degrees back and 25-37 in, as medians per posture; the old cut at the
#: foot's ring, 5-11 and 3-17.)
THIGH_TOP_TILT = np.radians(30.0)
#: the plane passes this many limb radii above the root ring's centre (the
#: bound ring is 0.7 past the spreading onset) ...
THIGH_TOP_OFFSET = 0.75
#: ... and decides within this many limb radii of the root ring's centre
THIGH_TOP_REACH = 2.5

#: a thigh holds no node farther from its bone (knee to root-ring centre)
#: than this many times its nodes' median distance: a thigh's ball, grown
#: across a contact, takes in the belly, the chest (squatting) and the
#: other thigh's flesh. (dev44 squats: of the thigh's nodes 1.5 times the
#: median or more out, 345 are torso and 51 thigh.)
THIGH_TUBE = 1.5

#: an upper arm resting on the torso (hanging, or crossed) is the tube this
#: many times its nodes' median distance round its own principal axis
#: (``share_by_own_tube``): where it touches the torso, the crease lies
#: there. Simulated on the final labels of six development sets (ee7a5a3):
#: 1.7 beat 1.5 and 1.9 (and 1.2, 1.4, 2.0 on two of them); for every arm
#: it took the deltoid's cap off arms held out (T-pose, squat), so it is
#: kept to arms that hang or cross (mIoU +0.0024 and +0.0029 on two sets
#: of three; the pipeline, +0.0028 on 13 sets).
UPPER_ARM_TUBE = 1.7

#: round an arm's root, what the peeling left to the torso but stands this
#: many limb radii or more out past the torso's innermost shell is arm: the
#: armholes are planes, the crease where the arm meets the torso is not.
#: (17171, the arms neither spilled, crossed nor held: of the torso's nodes
#: within ``ARM_ROOT_REACH`` radii of the root ring's centre and a radius or
#: more off the shell, 75% are truly upper arm; half a radius or more, 45%.)
ARM_OFF_SHELL = 1.0
#: ... within this many limb radii of the root ring's centre ...
ARM_ROOT_REACH = 3.0
#: ... of an upper arm raised no more than this above level (elbow over the
#: root, along the torso's axis): over a raised arm's root the shoulder's
#: top stands off the shell too (17171 and 8888: of the nodes it would
#: claim past 30 degrees, 44 of 173 are truly arm; below, 1,279 of 1,616)
ARM_OFF_SHELL_MAX_ELEVATION = np.radians(30.0)

#: metres round held hands' tip within which the two lower arms' nodes are
#: shared out again by side (about a hand's length)
HELD_HANDS_REACH = 0.2

#: the landmarks at the tips of the limbs.
TIP_KEYS = ("fp1", "fp4", "fp7", "fp9")


def anchor_ring(
    points: np.ndarray, centre: np.ndarray, tree: cKDTree | None = None, width: float = 0.25
) -> np.ndarray:
    """The surface points nearest to a (possibly interior) landmark.

    Parameters
    ----------
    points : (w, 3) float
        Surface points.
    centre : (3,) float
        The landmark.
    tree : cKDTree, optional
        A tree of ``points``, to reuse.
    width : float
        Points up to ``(1 + width)`` times the nearest distance are in the ring.

    Returns
    -------
    ring : (r,) int
        Indices into ``points``; a single index for a landmark on the surface.
    """
    tree = tree or cKDTree(points)
    nearest, _ = tree.query(centre, k=1)
    ring = tree.query_ball_point(centre, r=nearest * (1.0 + width) + 1e-9)
    return np.asarray(sorted(ring), dtype=np.int64)


def detour(graph: sparse.csr_matrix, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """How much longer than the shortest a path from ``start`` to ``end`` through each node is.

    Its sublevel sets are geodesic ellipses: a limb segment between its two
    landmarks, without what lies beside its far end (a thigh under a resting
    hand), which equation 14's ball round one landmark takes too.

    Parameters
    ----------
    graph : (w, w) sparse matrix
    start, end : (s,) int and (e,) int
        Nodes of the two landmarks (a tip, or a joint's anchor ring).

    Returns
    -------
    excess : (w,) float
        Metres; ``inf`` where a node is cut off from either end, and
        everywhere when the ends are cut off from each other.
    """
    from_start = csgraph.dijkstra(graph, directed=False, indices=start, min_only=True)
    shortest = float(np.min(from_start[end]))
    if not np.isfinite(shortest):
        return np.full(graph.shape[0], np.inf)
    from_end = csgraph.dijkstra(graph, directed=False, indices=end, min_only=True)
    return from_start + from_end - shortest


def _main_piece(graph: sparse.csr_matrix, alive: np.ndarray) -> np.ndarray:
    """(w,) bool: the alive nodes of the largest connected piece of the alive subgraph."""
    sub_nodes = np.flatnonzero(alive)
    piece = np.zeros(len(alive), dtype=bool)
    if len(sub_nodes) == 0:
        return piece
    _, comp = csgraph.connected_components(graph[sub_nodes][:, sub_nodes], directed=False)
    piece[sub_nodes[comp == np.bincount(comp).argmax()]] = True
    return piece


def _usable_anchor(graph: sparse.csr_matrix, piece: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """The anchor nodes that lie on ``piece``; if none do (an earlier part took
    them, or the cut left them stranded on a crumb), the node of ``piece``
    nearest to them on the whole graph. Empty when nothing is reachable."""
    nodes = np.asarray(nodes, dtype=np.int64)
    inside = nodes[piece[nodes]]
    if len(inside):
        return inside
    around = csgraph.dijkstra(graph, directed=False, indices=nodes, min_only=True)
    around[~piece] = np.inf
    if not np.isfinite(around).any():
        return inside
    return np.array([int(np.argmin(around))])


def _subgraph_distances(
    graph: sparse.csr_matrix, piece: np.ndarray, sources: np.ndarray
) -> np.ndarray:
    """Geodesic distance from the nearest of ``sources`` within the ``piece`` nodes; (w,) float."""
    out = np.full(len(piece), np.inf)
    src = _usable_anchor(graph, piece, sources)
    if len(src) == 0:
        return out
    sub_nodes = np.flatnonzero(piece)
    local = -np.ones(len(piece), dtype=np.int64)
    local[sub_nodes] = np.arange(len(sub_nodes))
    sub = graph[sub_nodes][:, sub_nodes]
    out[sub_nodes] = csgraph.dijkstra(sub, directed=False, indices=local[src], min_only=True)
    return out


def peel_parts(
    graph: sparse.csr_matrix,
    rings: dict[str, np.ndarray],
    parts: tuple[int, ...],
    labels: np.ndarray,
    remaining: np.ndarray,
    head_top: np.ndarray | None = None,
    bounds: dict[int, np.ndarray] | None = None,
    confine: dict[int, np.ndarray] | None = None,
) -> None:
    """Cut ``parts`` in order with equation 14, updating ``labels`` and ``remaining`` in place.

    Parameters
    ----------
    graph : (w, w) sparse matrix
        Surface graph with edge lengths.
    rings : dict of str to (r,) int
        Landmark key (``fp1`` ... ``fp13``) to its anchor ring (node indices).
    parts : tuple of int
        Part ids to cut, in order (each bounded as in Table 2).
    labels : (w,) int
        Labels so far; the cut parts are written into it.
    remaining : (w,) bool
        Nodes not yet labelled; the cut parts are removed from it.
    head_top : (h,) int, optional
        Nodes at the top of the head, the fifth tip.
    bounds : dict of int to (r,) int, optional
        Part id -> nodes to measure eq. 14's radius to, instead of the
        proximal landmark's ring (e.g. the whole ring where an arm meets the
        torso, rather than the armpit alone).
    confine : dict of int to (w,) bool, optional
        Part id -> the only nodes it may take.

    A part that starts at a tip (hand or foot) takes only points nearer that
    tip than any other tip (its geodesic Voronoi cell): when two tips touch,
    eq. 14's ball around one would otherwise swallow the other limb.
    """
    tips = [rings[k] for k in TIP_KEYS if k in rings] + ([head_top] if head_top is not None else [])
    for part in parts:
        distal, proximal = PART_BOUNDING_LANDMARKS[part]
        piece = _main_piece(graph, remaining)
        d = _subgraph_distances(graph, piece, rings[distal])
        target = bounds[part] if bounds and part in bounds else rings[proximal]
        reach = d[_usable_anchor(graph, piece, target)]
        reach = reach[np.isfinite(reach)]
        if len(reach) == 0:
            log.debug("part %d: %s unreachable from %s; nothing cut", part, proximal, distal)
            continue  # the proximal landmark is cut off: nothing sensible to take
        take = remaining & (d < float(np.median(reach)))
        if confine and part in confine:
            take &= confine[part]
        if distal in TIP_KEYS:
            # a contact (hands held) must not hand the other limb to this one:
            # keep the tip's own geodesic Voronoi cell among all tips
            for other in tips:
                if other is rings[distal] or not piece[other].any():
                    continue  # a tip peeled with its limb competes no more
                take &= d <= _subgraph_distances(graph, piece, other)
        labels[take] = part
        remaining &= ~take
        log.debug("part %d: radius %.3f, %d nodes", part, float(np.median(reach)), int(take.sum()))


def split_head(
    graph: sparse.csr_matrix,
    rings: dict[str, np.ndarray],
    head_top: np.ndarray,
    labels: np.ndarray,
    remaining: np.ndarray,
) -> None:
    """Cut the upper torso (10) and leave the head (11) as the remainder, in place.

    The head's ball is equation 14 anchored at the top of the head with the
    neck as its bound; everything else that remains and is connected to the
    waist is upper torso, and the rest is head.
    """
    piece = _main_piece(graph, remaining)
    d_head = _subgraph_distances(graph, piece, head_top)
    reach = d_head[_usable_anchor(graph, piece, rings["fp13"])]
    reach = reach[np.isfinite(reach)]
    radius = float(np.median(reach)) if len(reach) else np.inf
    head = remaining & (d_head < radius)
    to_waist = _subgraph_distances(graph, _main_piece(graph, remaining & ~head), rings["fp12"])
    upper = remaining & ~head & np.isfinite(to_waist)
    labels[upper] = 10
    remaining &= ~upper
    head_side = remaining & np.isfinite(d_head)
    labels[head_side] = 11
    remaining &= ~head_side  # crumbs cut off from both stay for fill_unlabelled


def peel(
    graph: sparse.csr_matrix,
    rings: dict[str, np.ndarray],
    head_top: np.ndarray,
    alive: np.ndarray | None = None,
) -> np.ndarray:
    """Label working points part by part with equation 14, in Table 2 order.

    Parameters
    ----------
    graph : (w, w) sparse matrix
        Surface graph with edge lengths.
    rings : dict of str to (r,) int
        Landmark key (``fp1`` ... ``fp13``) to its anchor ring (node indices).
    head_top : (h,) int
        Nodes at the top of the head (the head's extremity).
    alive : (w,) bool, optional
        Body nodes to label (default all).

    Returns
    -------
    labels : (w,) int64
        Part id 1..11 for every alive node reached, 0 for nodes the peeling
        could not reach (see :func:`fill_unlabelled`) and for dead nodes.
    """
    n = graph.shape[0]
    remaining = np.ones(n, dtype=bool) if alive is None else alive.copy()
    labels = np.full(n, BACKGROUND, dtype=np.int64)
    peel_parts(graph, rings, LIMB_AND_TORSO_ORDER, labels, remaining, head_top)
    split_head(graph, rings, head_top, labels, remaining)
    return labels


def fill_unlabelled(
    points: np.ndarray, labels: np.ndarray, alive: np.ndarray | None = None, k: int = 5
) -> np.ndarray:
    """Give every alive point left at 0 the majority label of its nearest labelled points.

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
        0 where unlabelled.
    alive : (w,) bool, optional
        Points that must end with a body label (default all).
    k : int
        Labelled neighbours consulted.

    Returns
    -------
    labels : (w,) int64
        A copy with the holes filled.
    """
    labels = np.asarray(labels, dtype=np.int64).copy()
    alive = np.ones(len(points), dtype=bool) if alive is None else alive
    known = labels != BACKGROUND
    todo = alive & ~known
    if not todo.any() or not known.any():
        return labels
    k = min(k, int(known.sum()))
    _, idx = cKDTree(points[known]).query(points[todo], k=k)
    votes = labels[known][np.atleast_2d(idx.T).T.reshape(int(todo.sum()), k)]
    labels[todo] = [np.bincount(v).argmax() for v in votes]
    return labels


def merge_stray_pieces(
    graph: sparse.csr_matrix,
    labels: np.ndarray,
    max_share: float = STRAY_PIECE_SHARE,
    max_passes: int = 3,
) -> np.ndarray:
    """Give each part's stray pieces to the part round them.

    A part is one piece of surface. Where a part's nodes fall apart in
    ``graph`` into several pieces, every piece other than the largest that
    holds at most ``max_share`` of the part's nodes takes the label most of
    its edges to other parts lead to. Background (0) neither gives nor
    takes. Repeated (a merged piece can join a neighbour's stray piece to
    its main one) until nothing changes, at most ``max_passes`` times.

    Parameters
    ----------
    graph : (w, w) sparse matrix
        Surface graph (its edges only are read).
    labels : (w,) int
    max_share : float
    max_passes : int

    Returns
    -------
    labels : (w,) int64
        A copy with the stray pieces merged.
    """
    labels = np.asarray(labels, dtype=np.int64).copy()
    edges = sparse.coo_matrix(graph)
    rows, cols = edges.row, edges.col
    n_nodes = len(labels)
    for _ in range(max_passes):
        same = (labels[rows] == labels[cols]) & (labels[rows] != BACKGROUND)
        n_pieces, piece = csgraph.connected_components(
            sparse.coo_matrix(
                (np.ones(int(same.sum())), (rows[same], cols[same])), shape=(n_nodes, n_nodes)
            ),
            directed=False,
        )
        piece_size = np.bincount(piece, minlength=n_pieces)
        piece_part = np.zeros(n_pieces, dtype=np.int64)
        piece_part[piece] = labels
        part_size = np.bincount(labels)
        stray = np.zeros(n_pieces, dtype=bool)
        for part in np.unique(piece_part[piece_part != BACKGROUND]):
            own = np.flatnonzero(piece_part == part)
            main = own[np.argmax(piece_size[own])]
            stray[own] = (own != main) & (piece_size[own] <= max_share * part_size[part])
        crossing = (
            stray[piece[rows]] & (labels[cols] != labels[rows]) & (labels[cols] != BACKGROUND)
        )
        if not crossing.any():
            break
        votes = sparse.coo_matrix(
            (np.ones(int(crossing.sum())), (piece[rows[crossing]], labels[cols[crossing]])),
            shape=(n_pieces, int(labels.max()) + 1),
        ).tocsr()
        voted = np.flatnonzero(votes.getnnz(axis=1))
        winner = np.asarray(votes[voted].argmax(axis=1)).ravel()
        new_part = piece_part.copy()
        new_part[voted] = winner
        labels = new_part[piece]
    return labels


def split_torso_by_sections(
    points: np.ndarray,
    labels: np.ndarray,
    remaining: np.ndarray,
    waist: np.ndarray,
    neck: np.ndarray,
    perineum: np.ndarray,
    head_top: np.ndarray,
) -> None:
    """Cut what remains of the torso at the waist and neck sections, in place.

    The alternative to equation 14 for parts 9-11: SPEC places the waist line
    and neck points at the centres of the cross-sections where the parts
    meet, so the cuts are the planes through those centres, normal to the
    torso axis (perineum to neck) and to the neck axis (neck to head top).

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
        Written: 9 below the waist plane, 11 above the neck plane (within
        ``HEAD_HALF_WIDTH`` of the neck-to-crown length from that axis; wider
        points stay 0, for :func:`fill_unlabelled`), 10 between.
    remaining : (w,) bool
        Nodes to label; emptied.
    waist, neck, perineum, head_top : (3,) float
    """
    axis = neck - perineum
    axis /= np.linalg.norm(axis)
    up_neck = head_top - neck
    up_neck = up_neck / np.linalg.norm(up_neck)
    below = (points - waist) @ axis < 0
    above = (points - neck) @ up_neck > 0
    # the head and neck keep near their axis: what rises above the neck
    # plane out at the side (a shoulder, when the head tilts) is left at 0
    # for its neighbours (upper arm, upper torso) to claim
    offset = points - neck
    radial = np.linalg.norm(offset - np.outer(offset @ up_neck, up_neck), axis=1)
    wide = radial >= HEAD_HALF_WIDTH * np.linalg.norm(head_top - neck)
    labels[remaining & below] = 9
    labels[remaining & ~below & above & ~wide] = 11
    labels[remaining & ~below & ~above] = 10
    remaining[:] = False


def claim_beyond_armholes(
    points: np.ndarray,
    labels: np.ndarray,
    remaining: np.ndarray,
    underarms: dict[int, tuple[np.ndarray, int]],
    perineum: np.ndarray,
    neck: np.ndarray,
    left: np.ndarray,
) -> None:
    """Give what remains beyond each armhole to its upper arm, in place.

    The armhole (the tailor's armscye) runs from the underarm up over the
    shoulder, and seen from the front it is nearly parallel to the torso.
    So the upper arm is also what lies beyond the plane through the
    underarm that holds the torso axis (perineum to neck) and the front,
    above the underarm: the deltoid over the shoulder, where the limb's
    rings stop short, and an arm pressed to the side, which the hand's
    rings lose at the contact.

    An underarm nearer the axis than ``MIN_UNDERARM_OFFSET`` of the
    perineum-to-neck length is not at the torso's side; the other side's
    plane, mirrored, stands in for it, and if neither is at the side
    nothing is claimed.

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
        Written: the part id of each claimed node.
    remaining : (w,) bool
        Nodes that may be claimed; claimed nodes are removed.
    underarms : dict
        Upper-arm part id -> (underarm (3,) float, side): side is +1 for
        the arm on the ``left`` side of the torso, -1 for the other.
    perineum, neck : (3,) float
    left : (3,) float
        Unit vector to the person's left.
    """
    axis = neck - perineum
    length = float(np.linalg.norm(axis))
    axis = axis / length
    lateral = perpendicular_unit(left, axis)
    offsets = {
        part: float((xyz - perineum) @ (side * lateral)) / length
        for part, (xyz, side) in underarms.items()
    }
    for part, (xyz, side) in underarms.items():
        offset = offsets[part]
        if offset < MIN_UNDERARM_OFFSET:
            others = [o for p, o in offsets.items() if p != part and o >= MIN_UNDERARM_OFFSET]
            if not others:
                continue
            offset = others[0]
        beyond = (points - perineum) @ (side * lateral) > offset * length
        claim = remaining & beyond & ((points - xyz) @ axis > 0.0)
        labels[claim] = part
        remaining &= ~claim


#: the armhole's lean: its plane's normal rises above the torso's lateral
#: direction by ``[0]`` plus ``[1]`` times the upper arm's elevation
#: (radians; elevation over the plane normal to the torso axis). A linear
#: fit to the true boundary within 0.15 m of the underarm, 88 development
#: arms (seed 101, every posture): 24 degrees + 0.45 x elevation,
#: residual 6.5 degrees.
ARMHOLE_LEAN = (np.radians(24.0), 0.45)

#: the lean no arm exceeds: raised arms (elevation 77-80 degrees) measured
#: 44-46, not the 59 of the linear fit.
MAX_ARMHOLE_LEAN = np.radians(45.0)

#: share of the perineum-to-neck length round the underarm that the
#: leaning armhole plane re-cuts.
ARMHOLE_REACH = 0.25


def armhole_side(
    points: np.ndarray,
    underarm: np.ndarray,
    elbow: np.ndarray,
    perineum: np.ndarray,
    neck: np.ndarray,
    outward: np.ndarray,
) -> np.ndarray:
    """Signed distance to the leaning armhole plane, positive on the arm's side.

    The true upper-arm/torso boundary near the underarm is close to a
    plane (a linear fit parts 97-99% of the points within 0.15 m), and the
    plane leans with the arm: its normal rises above the torso's lateral
    direction by about 34 degrees with the arm held level, 23 in A-pose and
    -7 with the arm hanging (``ARMHOLE_LEAN``, capped at
    ``MAX_ARMHOLE_LEAN``: a raised arm's measured 45).

    Parameters
    ----------
    points : (w, 3) float
    underarm, elbow, perineum, neck : (3,) float
        The plane passes through ``underarm``; the upper arm's elevation is
        that of underarm to elbow over the plane normal to the torso axis
        (perineum to neck).
    outward : (3,) float
        Direction from the torso's midline towards this arm's side.

    Returns
    -------
    side : (w,) float
        Metres; > 0 beyond the armhole.
    """
    axis = neck - perineum
    axis = axis / np.linalg.norm(axis)
    lateral = perpendicular_unit(outward, axis)
    lean = ARMHOLE_LEAN[0] + ARMHOLE_LEAN[1] * elevation(elbow - underarm, axis)
    lean = min(lean, MAX_ARMHOLE_LEAN)
    normal = np.cos(lean) * lateral + np.sin(lean) * axis
    return (points - underarm) @ normal


def cut_armhole(
    points: np.ndarray,
    labels: np.ndarray,
    remaining: np.ndarray,
    part: int,
    underarm: np.ndarray,
    elbow: np.ndarray,
    perineum: np.ndarray,
    neck: np.ndarray,
    outward: np.ndarray,
) -> None:
    """Share an upper arm and the torso round its underarm at the leaning armhole, in place.

    Within ``ARMHOLE_REACH`` perineum-to-neck lengths of the underarm and
    below the neck, the torso's nodes (``remaining``) beyond the plane of
    :func:`armhole_side` become ``part``, and ``part``'s nodes inside it go
    back to the torso (unlabelled, ``remaining``). Nothing else moves.

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
    remaining : (w,) bool
    part : int
        The upper arm's part id.
    underarm, elbow, perineum, neck, outward : (3,) float
        As :func:`armhole_side`.
    """
    axis = neck - perineum
    reach = ARMHOLE_REACH * float(np.linalg.norm(axis))
    zone = (np.linalg.norm(points - underarm, axis=1) < reach) & ((points - neck) @ axis < 0.0)
    zone &= (labels == part) | remaining
    beyond = armhole_side(points, underarm, elbow, perineum, neck, outward) > 0.0
    to_arm = zone & beyond & remaining
    to_torso = zone & ~beyond & (labels == part)
    labels[to_arm] = part
    remaining[to_arm] = False
    labels[to_torso] = BACKGROUND
    remaining[to_torso] = True


def thigh_top_plane(
    root_centre: np.ndarray,
    root_radius: float,
    axis: np.ndarray,
    front: np.ndarray,
    outward: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The oblique plane at the top of a straight thigh.

    Parameters
    ----------
    root_centre : (3,) float
        Centre of the thigh's root ring (where the foot's rings spread).
    root_radius : float
        The thigh's radius at the root (``LimbProfile.root_radius``).
    axis : (3,) float
        Torso axis, perineum to neck (any length: it is normalised here).
    front, outward : (3,) float
        Unit vectors to the person's front and to this thigh's side; only
        their parts normal to ``axis`` count.

    Returns
    -------
    point : (3,) float
        ``THIGH_TOP_OFFSET`` limb radii up the axis from the root centre.
    normal : (3,) float
        Unit; towards the torso. It leans ``THIGH_TOP_TILT`` from the axis
        towards the back and towards the midline, so the plane rises to the
        front and the side of the hip.
    """
    axis = axis / np.linalg.norm(axis)
    lean = np.tan(THIGH_TOP_TILT)
    normal = axis.copy()
    for direction in (front, outward):  # one along the axis has no lean to give
        normal -= lean * perpendicular_unit(direction, axis)
    point = root_centre + THIGH_TOP_OFFSET * root_radius * axis
    return point, normal / np.linalg.norm(normal)


def cut_thigh_top(
    points: np.ndarray,
    labels: np.ndarray,
    remaining: np.ndarray,
    part: int,
    plane: tuple[np.ndarray, np.ndarray],
    region: np.ndarray,
) -> None:
    """Share a thigh's top and the torso out by a plane, in place.

    Within ``region``, what remains below the plane becomes ``part``, and
    what ``part`` holds above it remains (for the torso's parts).

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
        Written.
    remaining : (w,) bool
        Nodes not yet labelled; written.
    part : int
        The thigh's part id.
    plane : tuple
        (point (3,) float, unit normal (3,) float towards the torso), as
        from ``thigh_top_plane``.
    region : (w,) bool
        Nodes the plane decides: round the hip, on the thigh's side.
    """
    point, normal = plane
    below = region & ((points - point) @ normal < 0.0)
    take = below & remaining
    labels[take] = part
    remaining &= ~take
    give = region & ~below & (labels == part)
    labels[give] = BACKGROUND
    remaining |= give


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of ``points`` (n, 3) to the segment ``a``-``b``; (n,) float."""
    ab = b - a
    t = np.clip((points - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def claim_resting_forearms(
    points: np.ndarray,
    graph: sparse.csr_matrix,
    labels: np.ndarray,
    remaining: np.ndarray,
    off_torso: np.ndarray,
    arms: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]],
    axis: np.ndarray,
    reach: float,
) -> None:
    """Give each lower arm what stands off the torso beside it, in place.

    A forearm or hand resting on the torso is cut short by the peeling (a
    spilled arm keeps to its geodesic ellipse, no arm takes the torso's own
    surface), and what is left of it stands out past that surface. Such
    ``remaining`` nodes of ``off_torso`` go to the lower arm nearest through
    them, within ``reach``, when they lie nearer its forearm's bone than its
    upper arm's and below its underarm: the upper arm and the shoulder stand
    off the torso too.

    Parameters
    ----------
    points : (w, 3) float
    graph : (w, w) sparse matrix
        Surface graph with edge lengths.
    labels : (w,) int
        Written.
    remaining : (w,) bool
        Nodes not yet labelled; written.
    off_torso : (w,) bool
        Nodes standing off the torso's own surface.
    arms : dict
        Lower arm's part id -> (hand tip, elbow, underarm), each (3,) float.
    axis : (3,) float
        Up the torso (perineum to neck), for "below the underarm".
    reach : float
        Geodesic metres from the lower arm's nodes.
    """
    arm = np.isin(labels, list(arms))
    keep = np.flatnonzero(arm | (off_torso & remaining))
    sources = np.flatnonzero(arm[keep])
    if not len(sources):
        return
    sub = graph[keep][:, keep]
    dist, _, nearest = csgraph.dijkstra(
        sub, directed=False, indices=sources, min_only=True, return_predecessors=True
    )
    candidate = ~arm[keep] & (dist <= reach)
    nodes, part = keep[candidate], labels[keep[nearest[candidate]]]
    take = np.zeros(len(nodes), dtype=bool)
    for lower, (hand, elbow, underarm) in arms.items():
        mine = part == lower
        xyz = points[nodes[mine]]
        forearm = _segment_distance(xyz, hand, elbow) <= _segment_distance(xyz, elbow, underarm)
        take[mine] = forearm & ((xyz - underarm) @ axis < 0.0)
    labels[nodes[take]] = part[take]
    remaining[nodes[take]] = False


def claim_off_the_shell(
    points: np.ndarray,
    labels: np.ndarray,
    remaining: np.ndarray,
    part: int,
    root_centre: np.ndarray,
    root_radius: float,
    elbow: np.ndarray,
    axis: np.ndarray,
    shell_excess: np.ndarray,
) -> None:
    """Give an upper arm what stands off the torso round its root, in place.

    ``remaining`` nodes within ``ARM_ROOT_REACH`` limb radii of the root
    ring's centre that lie ``ARM_OFF_SHELL`` radii or more out past the
    torso's innermost shell become ``part``: the armholes' planes leave
    some of the arm's flesh over the armpit's corner to the torso. Not for
    an arm raised more than ``ARM_OFF_SHELL_MAX_ELEVATION``.

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
        Written.
    remaining : (w,) bool
        Nodes not yet labelled; written.
    part : int
        The upper arm's part id.
    root_centre : (3,) float
    root_radius : float
        The limb's radius near its root, metres.
    elbow : (3,) float
    axis : (3,) float
        Up the torso (perineum to neck).
    shell_excess : (w,) float
        How far each node lies out past the torso's innermost shell, metres
        (``inf`` where there is no shell: above the neck, below the crotch).
    """
    if elevation(np.asarray(elbow, float) - root_centre, axis) > ARM_OFF_SHELL_MAX_ELEVATION:
        return
    near = np.linalg.norm(points - root_centre, axis=1) < ARM_ROOT_REACH * root_radius
    off = np.isfinite(shell_excess) & (shell_excess >= ARM_OFF_SHELL * root_radius)
    take = remaining & near & off
    labels[take] = part
    remaining[take] = False


def split_held_hands(
    points: np.ndarray,
    labels: np.ndarray,
    tip: np.ndarray,
    left_side: np.ndarray,
    reach: float = HELD_HANDS_REACH,
) -> None:
    """Share the lower arms' nodes round held hands by side, in place.

    Held hands leave one tip for both lower arms, and the nearer arm's
    geodesic ball takes most of both hands. They lie side by side, each on
    its own arm's side: of the nodes labelled 1 or 3 within ``reach`` of
    ``tip``, the half farther along ``left_side`` becomes 1 (the left lower
    arm), the other half 3.

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
        Written.
    tip : (3,) float
        The held hands' tip.
    left_side : (3,) float
        Towards the side of the arm labelled 1 and 2.
    reach : float
        Metres.
    """
    near = np.flatnonzero(np.isin(labels, (1, 3)) & (np.linalg.norm(points - tip, axis=1) < reach))
    if len(near) < 2:
        return
    lateral = points[near] @ np.asarray(left_side, float)
    labels[near] = np.where(lateral > np.median(lateral), 1, 3)


def split_limb_at_joint(
    points: np.ndarray,
    labels: np.ndarray,
    parts: tuple[int, int],
    bones: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> None:
    """Share a limb's two parts out again by the bone each point is nearest, in place.

    Equation 14 cuts the distal part at a level set of the tip's geodesic
    distance, which leans at the joint: from the toes the back of the knee
    is farther than its front, so the calf's top goes to the thigh and the
    kneecap to the shank. Nearest bone cuts through the joint instead,
    square to a straight limb and along the bisector of a bent one. It also
    moves the cut to a joint found after the peeling (an arm's elbow found
    from the forearm's length).

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
        Relabelled where it holds either part.
    parts : (distal, proximal) part ids
    bones : (distal point, joint, proximal point), each (3,) float
        A point on the distal bone's axis (mid-shank, or the hand's tip),
        the joint centre, and the limb's root (the hip's root-ring centre,
        or the underarm).
    """
    distal, proximal = parts
    far, joint, root = bones
    limb = np.flatnonzero((labels == distal) | (labels == proximal))
    nearer_distal = _segment_distance(points[limb], far, joint) <= _segment_distance(
        points[limb], joint, root
    )
    labels[limb] = np.where(nearer_distal, distal, proximal)


def share_by_own_tube(
    points: np.ndarray,
    labels: np.ndarray,
    part: int,
    elbow: np.ndarray,
    torso_parts: tuple[int, ...],
    to_part: int,
    factor: float = UPPER_ARM_TUBE,
    min_nodes: int = 20,
) -> np.ndarray:
    """Share an upper arm and the torso by the tube round the arm's own axis.

    Where an arm rests on the torso, the armholes and shells that part them
    are planes and guesses; the arm itself is a tube. Its axis is the
    principal axis of ``part``'s nodes, its radius their median distance
    from it. Along the axis from ``elbow`` to one radius past the part's top
    (its 98th percentile), torso nodes within ``factor`` radii of the axis
    join ``part``, and ``part``'s nodes farther out go to ``to_part``.

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
    part : int
        The upper arm's part id.
    elbow : (3,) float
        The arm's elbow; the tube starts there.
    torso_parts : tuple of int
        Part ids the arm may take nodes from.
    to_part : int
        Part id the arm's nodes outside the tube go to.
    factor : float
    min_nodes : int
        A part with fewer nodes is left as it is.

    Returns
    -------
    labels : (w,) int
        A new array.
    """
    labels = labels.copy()
    nodes = np.flatnonzero(labels == part)
    if len(nodes) < min_nodes:
        return labels
    centre = points[nodes].mean(axis=0)
    axis = np.linalg.svd(points[nodes] - centre, full_matrices=False)[2][0]
    elbow_along = float((np.asarray(elbow) - centre) @ axis)
    if elbow_along > 0.0:
        axis, elbow_along = -axis, -elbow_along  # from the elbow up the arm
    offset = points - centre
    along = offset @ axis
    radial = np.linalg.norm(offset - along[:, None] * axis, axis=1)
    radius = float(np.median(radial[nodes]))
    top = float(np.percentile(along[nodes], 98))
    zone = (along > elbow_along) & (along < top + radius)
    inside = radial < factor * radius
    labels[zone & inside & np.isin(labels, torso_parts)] = part
    labels[zone & ~inside & (labels == part)] = to_part
    return labels


def keep_to_tube(
    points: np.ndarray,
    labels: np.ndarray,
    remaining: np.ndarray,
    part: int,
    bone: tuple[np.ndarray, np.ndarray],
    factor: float,
) -> None:
    """Give back a part's nodes lying far from its bone, in place.

    A limb is a tube round its bone. The nodes of ``part`` farther from the
    bone than ``factor`` times their median distance become unlabelled and
    ``remaining`` (the torso's).

    Parameters
    ----------
    points : (w, 3) float
    labels : (w,) int
    remaining : (w,) bool
    part : int
    bone : two (3,) float
        The bone's ends (the knee and the thigh's root-ring centre).
    factor : float
    """
    nodes = np.flatnonzero(labels == part)
    if len(nodes) == 0:
        return
    distance = _segment_distance(points[nodes], *bone)
    out = nodes[distance > factor * np.median(distance)]
    labels[out] = BACKGROUND
    remaining[out] = True
