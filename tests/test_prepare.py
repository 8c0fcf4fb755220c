"""Tests for pcseg.prepare: body/background split, working subsample, canonical frame."""

from __future__ import annotations

import numpy as np
import pytest
from shapes import capsule_surface

from pcseg.errors import InputError
from pcseg.prepare import prepare_scan, voxel_representatives, voxel_size_for_count

# (a, b, radius) capsules of a stick person, metres, +z up, T-pose


@pytest.fixture(scope="module")
def body():
    return capsule_surface(30000)


def test_clean_body_is_all_body(body):
    prep = prepare_scan(body, target_points=3000)
    assert prep.body_mask.all()
    assert prep.units == "m" and prep.scale == 1.0 and prep.up_axis == "z"
    assert 2700 <= prep.n_working <= 3300
    # canonical frame contract
    canon = (body - prep.origin) @ prep.rotation.T * prep.scale
    assert np.allclose(canon[prep.working_index], prep.working_points)
    assert np.allclose(prep.to_input(prep.to_canonical(body)), body)
    assert canon[:, 2].min() == pytest.approx(0.0, abs=1e-9)  # origin at the lowest body point
    assert prep.diagnostics["height_m"] == pytest.approx(1.75, abs=0.02)
    # every body point maps to its nearest working point
    d_map = np.linalg.norm(canon - prep.working_points[prep.input_to_working], axis=1)
    d_all = np.min(np.linalg.norm(canon[:200, None] - prep.working_points[None], axis=2), axis=1)
    assert np.allclose(d_map[:200], d_all)
    assert len(np.unique(prep.working_points, axis=0)) == prep.n_working


def test_millimetres_y_up_gives_the_same_working_set(body):
    ref = prepare_scan(body, target_points=3000)
    mm = prepare_scan(body[:, [1, 2, 0]] * 1000.0, target_points=3000)
    assert mm.units == "mm" and mm.scale == 0.001 and mm.up_axis == "y"
    assert np.array_equal(ref.working_index, mm.working_index)
    assert np.allclose(ref.working_points, mm.working_points, atol=1e-9)


def test_reoriented_keeps_the_points_and_changes_only_the_frame(body):
    # a wrong up axis, then the true one: as if prepared with it from the start
    wrong = prepare_scan(body[:, [1, 2, 0]] * 1000.0, up="x", target_points=3000)
    right = wrong.reoriented("y", body[:, [1, 2, 0]] * 1000.0)
    assert right.up_axis == "y" and right.diagnostics["up_axis"] == "y"
    assert np.array_equal(right.working_index, wrong.working_index)
    inputs = body[:, [1, 2, 0]] * 1000.0
    assert np.allclose(right.to_canonical(inputs[right.working_index]), right.working_points)
    assert np.allclose(right.to_input(right.working_points), inputs[right.working_index])
    assert right.to_canonical(inputs)[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    assert right.diagnostics["height_m"] == pytest.approx(1.75, abs=0.02)
    # the same shape, stood up the way prepare_scan stands it with y up
    direct = prepare_scan(inputs, up="y", target_points=3000)
    assert np.allclose(direct.rotation, right.rotation)
    assert np.allclose(right.to_canonical(inputs), direct.to_canonical(inputs), atol=0.01)


def test_shuffling_and_translating_give_the_same_working_points(body):
    ref = prepare_scan(body, target_points=3000)
    perm = np.random.default_rng(5).permutation(len(body))
    moved = prepare_scan(body[perm] + np.array([12.0, -3.0, 0.5]), target_points=3000)
    assert np.array_equal(np.sort(perm[moved.working_index]), np.sort(ref.working_index))
    assert np.array_equal(moved.input_to_working >= 0, np.ones(len(body), bool))


def test_floor_outliers_and_small_cluster_become_background(body):
    rng = np.random.default_rng(3)
    floor = np.c_[rng.uniform(-1.5, 1.5, (30000, 2)), rng.normal(0, 0.003, 30000)]
    outliers = rng.uniform(-3, 3, (40, 3)) + [0, 0, 1]
    cluster = rng.normal(0, 0.02, (200, 3)) + [1.2, 0.8, 1.0]
    pts = np.vstack([body, floor, outliers, cluster])
    truth = np.r_[np.ones(len(body), bool), np.zeros(len(pts) - len(body), bool)]
    # millimetres, Y up: the floor must not spoil the unit guess, and gives the up axis
    prep = prepare_scan(pts[:, [1, 2, 0]] * 1000.0, target_points=3000)
    assert prep.units == "mm" and prep.up_axis == "y"
    assert prep.diagnostics["up_guessed"] == "floor"
    assert not prep.body_mask[~truth].any()
    assert prep.body_mask[truth].mean() > 0.99  # only the soles' lowest millimetres go
    assert np.all(prep.input_to_working[~prep.body_mask] == -1)


def test_floor_under_an_upside_down_scan_gives_negative_up(body):
    rng = np.random.default_rng(4)
    floor = np.c_[rng.uniform(-1.5, 1.5, (30000, 2)), rng.normal(0, 0.003, 30000)]
    pts = np.vstack([body, floor]) * np.array([1.0, -1.0, -1.0])  # a half turn about x
    prep = prepare_scan(pts, target_points=2000)
    assert prep.up_axis == "-z"
    assert prep.working_points[:, 2].max() == pytest.approx(1.74, abs=0.02)


def test_nan_and_duplicate_points(body):
    pts = np.vstack([body, body[:500]])  # 500 exact duplicates
    pts[7] = np.nan
    prep = prepare_scan(pts, target_points=3000)
    assert not prep.body_mask[7] and prep.input_to_working[7] == -1
    assert len(np.unique(prep.working_points, axis=0)) == prep.n_working
    # duplicates map to the same working point as their originals
    dup = np.arange(500) != 7  # the NaN's duplicate is itself a body point
    assert np.array_equal(prep.input_to_working[len(body) :][dup], prep.input_to_working[:500][dup])
    assert prep.input_to_working[len(body) + 7] >= 0


def test_overrides_and_bad_options(body):
    prep = prepare_scan(body * 100.0, units="cm", up="z", target_points=2000)
    assert prep.units == "cm" and prep.diagnostics["units_guessed"] is False
    assert prepare_scan(body * 100.0, units=0.01, target_points=2000).scale == 0.01
    with pytest.raises(InputError, match="units"):
        prepare_scan(body, units="furlong")
    with pytest.raises(InputError, match="up axis"):
        prepare_scan(body, up="w")
    with pytest.raises(InputError, match="guess the units"):
        prepare_scan(body * 1e5)
    with pytest.raises(InputError):
        prepare_scan(np.zeros((100, 2)))


def test_small_mesh_keeps_its_faces():
    from shapes import uv_sphere_mesh

    verts, faces = uv_sphere_mesh(30, 60)
    verts = verts * np.array([0.3, 0.2, 0.9]) + [0, 0, 0.9]
    verts = np.vstack([verts, verts[:10]])  # duplicates, unreferenced
    prep = prepare_scan(verts, faces, target_points=2000)
    assert prep.working_faces is not None
    assert prep.diagnostics["working"] == "mesh_vertices"
    assert prep.n_working == len(verts) - 10
    assert prep.working_faces.max() < prep.n_working


def test_voxel_helpers_are_order_independent():
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 1, (5000, 3))
    pts[:100] = pts[100:200]  # duplicates
    lo = np.zeros(3)
    size = voxel_size_for_count(pts, 500, lo)
    reps, vox = voxel_representatives(pts, size, lo)
    perm = rng.permutation(len(pts))
    reps2, _ = voxel_representatives(pts[perm], size, lo)
    assert np.allclose(np.sort(pts[reps], axis=0), np.sort(pts[perm][reps2], axis=0))
    assert np.all(vox[reps] == np.arange(len(reps)))
