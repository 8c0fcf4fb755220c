"""The contact-free geodesic graph."""

import numpy as np
import pytest

from pcseg.geodesic import (
    DistanceMemo,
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
    pts = np.column_stack(
        [centre[0] + radius * np.cos(t.ravel()), centre[1] + radius * np.sin(t.ravel()), zz.ravel()]
    )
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


def sphere(radius, spacing, seed=0):
    """Fibonacci points on a sphere, about ``spacing`` apart."""
    n = int(4 * np.pi * radius**2 / spacing**2)
    i = np.arange(n) + 0.5
    phi, theta = np.arccos(1 - 2 * i / n), np.pi * (1 + 5**0.5) * i
    pts = radius * np.column_stack(
        [np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)]
    )
    return pts + 0.0003 * np.random.default_rng(seed).standard_normal(pts.shape)


def test_nested_surfaces_close_together_do_not_leak():
    """A sleeve over an arm: two closed surfaces 12 mm apart, sampled every 8 mm.

    A kNN graph bridges a gap of 1.5 sample spacings; the tangent test does
    not. (Closer than about one spacing nothing in the samples tells the two
    surfaces apart: see notes/segment.md.)
    """
    inner, outer = sphere(0.100, 0.008), sphere(0.112, 0.008, seed=1)
    pts = np.vstack([inner, outer])
    leaky = geodesic_graph(pts, max_normal_cosine=1.0, max_length_ratio=np.inf)
    clean = geodesic_graph(pts)
    assert np.isfinite(geodesic_distances(leaky, 0)[len(inner) :]).all()
    d = geodesic_distances(clean, 0)
    assert np.isinf(d[len(inner) :]).all()
    assert np.isfinite(d[: len(inner)]).mean() > 0.99


def test_touching_cylinders_do_not_leak_with_the_crease_cut():
    """Two tubes side by side (thighs together) meet in a crease; the crease cut parts them.

    Off by default: at the working resolution of a body scan, fingers and wrists
    read as creases too (see notes/segment.md).
    """
    a = cylinder(centre=(0.0, 0.0))
    b = cylinder(centre=(0.101, 0.0), seed=1)
    pts = np.vstack([a, b])
    src = int(np.argmax(a[:, 0] - 10 * np.abs(a[:, 2] - 0.5)))  # on a, facing b, mid-height
    plain = geodesic_graph(pts)
    assert geodesic_distances(plain, src)[len(a) :].min() < 0.05, "the default graph leaks here"
    creased = geodesic_graph(pts, max_variation=0.025)
    assert np.isinf(geodesic_distances(creased, src)[len(a) :]).all()
    comp = largest_components(creased, min_share=0.0)
    big_a = np.bincount(comp[: len(a)]).argmax()
    big_b = np.bincount(comp[len(a) :]).argmax()
    assert {big_a, big_b} == {0, 1}
    assert big_a not in comp[len(a) :] and big_b not in comp[: len(a)]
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


def test_distance_memo_gives_the_distances_of_each_source_and_keeps_them():
    graph = geodesic_graph(cylinder(length=0.4))
    memo = DistanceMemo(graph)
    sources = [7, 300, 7, 1200]
    rows = memo(sources)
    assert rows.shape == (4, graph.shape[0])
    assert np.array_equal(rows, geodesic_distances(graph, sources))
    assert np.array_equal(memo(300), geodesic_distances(graph, 300))
    # a source seen before is served from what is kept: the graph is not
    # walked again (here, a graph twice as long would give other distances)
    memo.graph = graph * 2.0
    assert np.array_equal(memo(np.array([1200, 7])), rows[[3, 0]])
    assert np.allclose(memo(5), 2.0 * geodesic_distances(graph, 5))
    assert memo([]).shape == (0, graph.shape[0])
