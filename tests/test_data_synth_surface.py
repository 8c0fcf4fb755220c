"""data_synth.surface: the body mesh is closed, outward, on the level set, human-sized."""

from __future__ import annotations

import numpy as np
import pytest

from data_synth.anthropometry import BodyShape
from data_synth.body import build_body
from data_synth.poses import POSES, pose_spec
from data_synth.surface import DEFAULT_STEP, extract_mesh

AVERAGE = BodyShape(stature_m=1.75)


def _mesh(pose, shape=AVERAGE, seed=0):
    body = build_body(shape, pose_spec(pose, np.random.default_rng(seed)))
    return body, *extract_mesh(body)


@pytest.fixture(scope="module")
def arms_down():
    return _mesh("arms_down")


def test_mesh_is_closed_and_manifold(arms_down):
    _, verts, faces = arms_down
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)
    assert faces.min() == 0 and faces.max() == len(verts) - 1


@pytest.mark.parametrize("pose", POSES)
def test_every_posture_gives_one_closed_surface(pose):
    _, verts, faces = _mesh(pose, BodyShape(stature_m=1.6, girth=1.2, sex="female"), seed=9)
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)
    # Euler characteristic of a sphere-like closed surface (a blend may add a handle,
    # e.g. joined hands or arms resting on the body)
    chi = len(verts) - len(counts) + len(faces)
    assert chi <= 2 and chi % 2 == 0


def test_normals_point_out_and_volume_is_human(arms_down):
    body, verts, faces = arms_down
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    assert 0.045 < volume < 0.11  # cubic metres: 45-110 litres for 1.75 m, average build
    normals = np.cross(b - a, c - a)
    centroids = (a + b + c) / 3.0
    eps = 0.003
    n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    step = 20
    outside = body.sdf(centroids[::step] + eps * n[::step])
    inside = body.sdf(centroids[::step] - eps * n[::step])
    assert np.mean(outside > 0) > 0.99 and np.mean(inside < 0) > 0.99


def test_vertices_lie_on_the_zero_level_set(arms_down):
    body, verts, _ = arms_down
    d = body.sdf(verts[::10])
    assert np.abs(d).max() < 0.5 * DEFAULT_STEP * 1.75


def test_height_is_the_stature(arms_down):
    _, verts, _ = arms_down
    assert np.ptp(verts[:, 2]) == pytest.approx(1.75, rel=0.03)


def test_heavier_bodies_have_more_volume():
    volumes = []
    for girth in (0.8, 1.4):
        _, verts, faces = _mesh("t_pose", BodyShape(stature_m=1.7, girth=girth))
        a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
        volumes.append(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
    assert volumes[1] > 1.4 * volumes[0]
