"""Tests for pcseg.features: eq. 12-13, Steps 3-6, and the invariances of the whole chain."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import sparse
from scipy.spatial.transform import Rotation
from shapes import SEGMENTS, capsule_surface, uv_sphere_mesh

from pcseg.errors import InputError
from pcseg.features import (
    detect_features,
    dhks,
    dhks_score,
    feature_points,
    input_point_hks,
    knn_neighbours,
    local_maxima,
    merge_redundant,
    surface_graph,
    top_points,
)
from pcseg.hks import diffusion_times

# a stick person of capsules (metres, +z up, T-pose) and its five extremity tips
TIPS = np.array(
    [[0, 0, 1.75], [-0.795, 0, 1.4], [0.795, 0, 1.4], [-0.12, 0, 0.01], [0.12, 0, 0.01]]
)
FAST = dict(target_points=3000, n_eigs=60)


@pytest.fixture(scope="module")
def body():
    return capsule_surface(25000)


@pytest.fixture(scope="module")
def result(body):
    return detect_features(body, **FAST)


# ----------------------------------------------------------------- pure pieces


def test_dhks_and_p_t_follow_eq_12_13():
    hks = np.array([[4.0, 1.0], [2.0, 1.0], [1.0, 3.0], [3.0, 2.0]])
    nb = np.array([[1, 2], [0, 3], [3, 1], [0, 2]])
    d = dhks(hks, nb)
    assert d.shape == (4, 2, 2)
    assert np.allclose(d[0, :, 0], [4 - 2, 4 - 1])
    p = dhks_score(hks, nb)
    assert np.allclose(p[0], [(2 + 3) / 4, (0 - 2) / 1])
    assert np.allclose(p, d.sum(axis=1) / hks)
    # any per-time scaling (units, normalisation) leaves p_t alone
    assert np.allclose(dhks_score(hks * [7.0, 1e-6], nb), p)
    with pytest.raises(InputError):
        dhks_score(hks, nb[:3])


def test_knn_neighbours_exclude_the_point_itself():
    pts = np.random.default_rng(0).uniform(size=(300, 3))
    pts[10] = pts[11]  # a duplicate
    nb = knn_neighbours(pts, 5)
    assert nb.shape == (300, 5)
    assert not np.any(nb == np.arange(300)[:, None])
    assert 11 in nb[10] and 10 in nb[11]


def _path_graph(n):
    i = np.arange(n - 1)
    g = sparse.coo_matrix((np.ones(n - 1), (i, i + 1)), shape=(n, n)).tocsr()
    return g.maximum(g.T)


def test_local_maxima_and_top_points_on_a_path():
    h = np.array([[1.0], [3.0], [2.0], [5.0], [4.0], [4.5]])
    is_max = local_maxima(h, _path_graph(6))
    assert is_max[:, 0].tolist() == [False, True, False, True, False, True]
    p = np.array([[0.1], [0.5], [0.9], [0.2], [0.3], [0.4]])
    assert top_points(p, 2)[0].tolist() == [2, 1]
    assert top_points(p, 2, is_max)[0].tolist() == [1, 5]
    assert top_points(p, 10, is_max)[0].tolist() == [1, 5, 3]


def test_merge_redundant_keeps_the_strongest_of_each_group():
    g = _path_graph(20)  # unit edges
    cands = np.array([0, 1, 2, 10, 11, 19])
    strength = np.array([1.0, 3.0, 2.0, 0.5, 0.7, 0.1])
    kept, members = merge_redundant(cands, strength, g, radius=2.5)
    assert cands[kept].tolist() == [1, 11, 19]
    assert [sorted(cands[m].tolist()) for m in members] == [[0, 1, 2], [10, 11], [19]]


def test_feature_points_unions_times_and_merges(result):
    # a synthetic field with two bumps at the hands, on the (regular) working points
    pts = result.prepared.working_points
    tips = result.prepared.to_canonical(TIPS)
    d2 = np.sum((pts[:, None] - tips[None, 1:3]) ** 2, axis=2)
    h = np.stack([np.exp(-d2 / s).sum(axis=1) + 0.1 for s in (0.05, 0.2)], axis=1)
    cands, scores, times = feature_points(pts, h, k=5, l=50)
    assert len(cands) >= 2
    ends = np.sort(pts[cands[:2], 0])
    assert ends[0] < -0.7 and ends[1] > 0.7
    assert np.all(np.diff(scores) <= 0)
    assert all(t.tolist() == [0, 1] for t in times[:2])
    unmerged, _, _ = feature_points(pts, h, k=5, l=50, merge_radius=0.0)
    assert len(unmerged) >= len(cands)


def test_surface_graph_is_symmetric_with_edge_lengths(body):
    pts = body[:2000]
    g = surface_graph(pts, k=6)
    assert abs(g - g.T).max() == 0
    i, j = g.nonzero()
    assert np.allclose(g[i, j].A1, np.linalg.norm(pts[i] - pts[j], axis=1))


# ----------------------------------------------------------------- the whole chain


def test_the_five_tips_are_the_strongest_candidates(result):
    prep = result.prepared
    tips = prep.to_canonical(TIPS)
    top5 = result.candidate_points[:5]
    d = np.linalg.norm(tips[:, None] - top5[None], axis=2)
    assert np.all(d.min(axis=1) < 0.05)  # every tip has a candidate within 5 cm
    assert len(set(d.argmin(axis=1))) == 5  # and they are five different ones
    assert result.candidate_scores[4] > 2 * result.candidate_scores[5]
    assert result.hks.shape == (prep.n_working, 8)
    assert all(len(t) >= 1 for t in result.candidate_times)
    assert 8 <= len(result.candidates) <= 60


def _same_field(a, b):
    body = np.isfinite(a[:, 0])
    assert np.array_equal(body, np.isfinite(b[:, 0]))
    return np.median(np.abs(a[body] - b[body]) / a[body], axis=0)


@pytest.fixture(scope="module")
def reference_hks(body):
    return input_point_hks(body, n_times=6, **FAST)


def test_hks_is_unchanged_by_units_axes_order_and_translation(body, reference_hks):
    """Exact symmetries of the pipeline: same working set, so the same HKS to round-off."""
    perm = np.random.default_rng(1).permutation(len(body))
    moved = body[perm][:, [1, 2, 0]] * 1000.0 + np.array([5e3, -2e3, 7e2])  # mm, Y up, shuffled
    h = input_point_hks(moved, n_times=6, **FAST)
    back = np.empty_like(h)
    back[perm] = h
    assert np.all(_same_field(reference_hks, back) < 1e-6)


def test_hks_is_nearly_unchanged_by_a_rotation(body):
    """A general rotation changes the voxel grid, hence the working set.

    Tolerance: 2% median relative difference at every time, at the default
    working resolution (at 3000 points it is about 3%).
    """
    rot = Rotation.from_euler("zyx", [37, 11, -8], degrees=True).as_matrix()
    ref = input_point_hks(body, n_times=6)
    h = input_point_hks(body @ rot.T, n_times=6, up="z")
    err = _same_field(ref, h)
    assert np.all(err < 0.02), err


def test_candidates_survive_rotation_scaling_and_shuffling(body, result):
    rot = Rotation.from_euler("z", 123, degrees=True).as_matrix()
    perm = np.random.default_rng(2).permutation(len(body))
    moved = (body[perm] @ rot.T) * 1000.0
    other = detect_features(moved, **FAST)
    ref_xyz = body[result.candidate_input_index[:5]]
    new_xyz = (moved[other.candidate_input_index[:5]] / 1000.0) @ rot  # back to the original frame
    d = np.linalg.norm(ref_xyz[:, None] - new_xyz[None], axis=2)
    # the working grid turns with the body, so a tip may move by a grid step or two:
    # tolerance 3% of the body height (1.75 m)
    assert np.all(d.min(axis=1) < 0.03 * 1.75)
    assert len(set(d.argmin(axis=1))) == 5


def test_reposing_keeps_the_tips_hks_rank():
    """T-pose -> A-pose (arms swung down 52 degrees, clear of the body): nearly an isometry.

    At the local and middle diffusion times each tip keeps its HKS rank among
    the working points (within 3 percentage points), hands and feet stay in
    the top 15%, and the five tips stay the five strongest candidates.
    """
    d = np.array([0.35, 0.0, -0.45]) / np.linalg.norm([0.35, 0.0, -0.45])
    a_pose = [
        seg
        if abs(seg[0][2] - 1.4) > 1e-9
        else ((np.sign(seg[0][0]) * 0.18, 0, 1.4), (np.sign(seg[0][0]) * 0.53, 0, 0.95), seg[2])
        for seg in SEGMENTS
    ]
    tips_a = TIPS.copy()
    tips_a[2] = np.array([0.53, 0, 0.95]) + 0.045 * d
    tips_a[1] = tips_a[2] * [-1, 1, 1]
    ranks = []
    for segs, tips in ((SEGMENTS, TIPS), (a_pose, tips_a)):
        res = detect_features(capsule_surface(20000, segs, seed=3), **FAST)
        prep = res.prepared
        tips_c = prep.to_canonical(tips)
        near = np.argmin(
            np.linalg.norm(prep.working_points[None] - tips_c[:, None], axis=2), axis=1
        )
        half = res.hks.shape[1] // 2
        ranks.append(
            np.array([[(res.hks[:, t] < res.hks[i, t]).mean() for t in range(half)] for i in near])
        )
        top5 = res.candidate_points[:5]
        assert np.all(np.linalg.norm(tips_c[:, None] - top5[None], axis=2).min(axis=1) < 0.06)
    assert np.all(np.abs(ranks[0] - ranks[1]) < 0.03), ranks
    # hands and feet stay near the top (the thick capsule feet measure 0.89-0.94)
    assert np.all(ranks[0][1:] > 0.85) and np.all(ranks[1][1:] > 0.85)


def test_background_gets_nan_hks(body):
    pts = np.vstack([body, [[9.0, 9.0, 9.0]]])
    h = input_point_hks(pts, n_times=3, **FAST)
    assert h.shape == (len(pts), 3)
    assert np.all(np.isnan(h[-1])) and np.all(np.isfinite(h[:-1]))


def test_explicit_times_and_parameters(body, result):
    times = diffusion_times(result.basis.evals, 3)
    res = detect_features(
        body, times=times, k=8, l=20, prepared=result.prepared, basis=result.basis
    )
    assert np.allclose(res.times, times)
    assert res.diagnostics["k"] == 8 and res.diagnostics["l"] == 20
    assert all(np.all(np.isin(t, times)) for t in res.candidate_times)


def test_reposing_a_synthetic_person_keeps_the_extremities_hks_rank():
    """data_synth, one person (seed) in three postures: HKS rank of hands, feet, head top.

    Measured spread between postures: at most 0.044 for hands and feet
    (ranks above 0.94) and 0.062 for the head top, whose rank sits mid-range
    (0.70-0.87) where ranks are most crowded; asserted: within 0.07, hands
    and feet above 0.9.
    """
    ds = pytest.importorskip("data_synth")
    ranks = []
    for pose in ("t_pose", "a_pose", "walking"):
        case = ds.generate_case(pose, 1)
        res = detect_features(case.points, **FAST)
        prep = res.prepared
        head = case.points[case.labels == 11]
        top = head[np.argmax(np.linalg.norm(head - case.landmarks["fp13"], axis=1))]
        tips = np.array([case.landmarks[k] for k in ("fp1", "fp4", "fp7", "fp9")] + [top])
        near = np.argmin(
            np.linalg.norm(prep.working_points[None] - prep.to_canonical(tips)[:, None], axis=2),
            axis=1,
        )
        half = res.hks.shape[1] // 2
        ranks.append(
            np.array([[(res.hks[:, t] < res.hks[i, t]).mean() for t in range(half)] for i in near])
        )
    ranks = np.array(ranks)  # (pose, extremity, time)
    assert np.all(ranks.max(axis=0) - ranks.min(axis=0) < 0.07), ranks
    assert np.all(ranks[:, :4] > 0.9), ranks


def test_a_small_mesh_uses_the_mesh_laplacian():
    """An elongated ellipsoid mesh: the two sharp ends are the two strongest candidates."""
    verts, faces = uv_sphere_mesh(40, 60)
    verts = verts * [0.15, 0.1, 0.85] + [0, 0, 0.85]
    res = detect_features(verts, faces, n_eigs=40)
    assert res.prepared.diagnostics["working"] == "mesh_vertices"
    assert res.prepared.working_faces is not None
    ends = np.sort(verts[res.candidate_input_index[:2], 2])
    assert ends[0] < 0.05 and ends[1] > 1.65
