"""The contact-free geodesic graph."""

import numpy as np
import pytest

from pcseg.geodesic import (
    estimate_normals,
    geodesic_distances,
    geodesic_graph,
    largest_components,
    path_to,
    shortest_path_tree,
)


def cylinder(radius=0.05, length=1.0, centre=(0.0, 0.0), n_around=40, step=0.008, seed=0):
    rng = np.random.default_rng(seed)
    z = np.arange(0.0, length, step)
    theta = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    t, zz = np.meshgrid(theta, z)
    pts = np.column_stack([centre[0] + radius * np.cos(t.ravel()), centre[1] + radius * np.sin(t.ravel()), zz.ravel()])
    return pts + 0.0005 * rng.standard_normal(pts.shape)


def test_normals_of_a_cylinder_are_radial():
    pts = cylinder()
    n, variation = estimate_normals(pts)
    assert np.percentile(variation, 99) < 0.025
    radial = pts[:, :2] / np.linalg.norm(pts[:, :2], axis=1, keepdims=True)
    cos = np.abs(np.einsum("ij,ij->i", n[:, :2], radial))
    assert np.median(cos) > 0.98
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)


def test_geodesic_along_a_cylinder_matches_its_length():
    pts = cylinder()
    graph = geodesic_graph(pts)
    bottom = int(np.argmin(pts[:, 2] + 10 * np.abs(pts[:, 1])))
    d = geodesic_distances(graph, bottom)
    top = np.flatnonzero(pts[:, 2] > pts[:, 2].max() - 1e-6)
    nearest_top = top[np.argmin(d[top])]
    euclid = np.linalg.norm(pts[nearest_top] - pts[bottom])
    assert np.isfinite(d).all()
    assert euclid <= d[nearest_top] <= 1.1 * euclid


def test_touching_cylinders_do_not_leak():
    """Two parallel tubes in contact (arms against the sides, thighs together)."""
    a = cylinder(centre=(0.0, 0.0))
    b = cylinder(centre=(0.101, 0.0), seed=1)
    pts = np.vstack([a, b])
    leaky = geodesic_graph(pts, max_normal_cosine=1.0, max_length_ratio=np.inf, max_variation=1.0)
    clean = geodesic_graph(pts)
    src = int(np.argmax(a[:, 0] - 10 * np.abs(a[:, 2] - 0.5)))  # on a, facing b, mid-height
    assert geodesic_distances(leaky, src)[len(a):].min() < 0.01
    assert np.isinf(geodesic_distances(clean, src)[len(a):]).all()
    comp = largest_components(clean, min_share=0.0)
    # the two largest pieces are one tube each; what the contact cut off is small
    big_a = np.bincount(comp[:len(a)]).argmax()
    big_b = np.bincount(comp[len(a):]).argmax()
    assert {big_a, big_b} == {0, 1}
    assert big_a not in comp[len(a):] and big_b not in comp[:len(a)]
    assert np.mean(np.isin(comp, (0, 1))) > 0.75


def test_graph_is_symmetric_with_positive_lengths():
    pts = cylinder(length=0.3)
    g = geodesic_graph(pts)
    assert abs(g - g.T).max() == 0
    assert g.data.min() > 0


def test_shortest_path_is_a_connected_walk():
    pts = cylinder(length=0.4)
    g = geodesic_graph(pts)
    d, pred = shortest_path_tree(g, 0)
    target = int(np.argmax(np.where(np.isfinite(d), d, -1)))
    path = path_to(pred, target)
    assert path[0] == 0 and path[-1] == target
    steps = np.array([g[path[i], path[i + 1]] for i in range(len(path) - 1)])
    assert np.all(steps > 0)
    assert steps.sum() == pytest.approx(d[target])


def test_small_components_are_flagged():
    pts = np.vstack([cylinder(length=0.5), cylinder(length=0.02, centre=(2.0, 2.0))])
    comp = largest_components(geodesic_graph(pts), min_share=0.05)
    assert (comp == -1).sum() > 0 and (comp == 0).sum() > 0.9 * len(pts)
