"""data_synth.sdf: primitive distance fields and the smooth union."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from data_synth.sdf import Ellipsoid, RoundCone, smooth_min


def test_round_cone_is_exact_distance_outside():
    cone = RoundCone(np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.4]), 0.08, 0.03)
    rng = np.random.default_rng(1)
    pts = rng.uniform(-0.3, 0.7, (300, 3))
    d = cone.sdf(pts)
    # the hull of the spheres: distance = min over spheres along the axis of |p - c| - r
    t = np.linspace(0, 1, 4001)
    centres = cone.a + t[:, None] * (cone.b - cone.a)
    radii = cone.ra + t * (cone.rb - cone.ra)
    brute = (np.linalg.norm(pts[:, None, :] - centres[None], axis=2) - radii[None]).min(axis=1)
    outside = brute > 0
    np.testing.assert_allclose(d[outside], brute[outside], atol=2e-4)
    assert np.all(d[~outside] <= 1e-4)


def test_round_cone_ends_and_side():
    cone = RoundCone(np.zeros(3), np.array([1.0, 0.0, 0.0]), 0.2, 0.2)
    pts = np.array([[-0.2, 0, 0], [1.2, 0, 0], [0.5, 0.2, 0], [0.5, 0, 0], [0.5, 0.5, 0]])
    np.testing.assert_allclose(cone.sdf(pts), [0, 0, 0, -0.2, 0.3], atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.02, 0.3), st.floats(0.02, 0.3), st.floats(0.02, 0.2))
def test_ellipsoid_is_zero_on_its_surface(a, b, c):
    rot, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(3, 3)))
    ell = Ellipsoid(np.array([0.1, -0.2, 0.3]), rot, np.array([a, b, c]))
    rng = np.random.default_rng(3)
    u = rng.normal(size=(50, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    surface = ell.centre + (u * [a, b, c]) @ rot.T
    assert np.abs(ell.sdf(surface)).max() < 1e-9
    assert np.all(ell.sdf(ell.centre + 0.5 * (surface - ell.centre)) < 0)
    assert np.all(ell.sdf(ell.centre + 1.5 * (surface - ell.centre)) > 0)
    lo, hi = ell.bounds()
    assert np.all(surface >= lo - 1e-9) and np.all(surface <= hi + 1e-9)


@settings(max_examples=60, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(0.001, 0.5))
def test_smooth_min_bounds(a, b, k):
    a_, b_ = np.array([a]), np.array([b])
    s = smooth_min(a_, b_, k)[0]
    assert s <= min(a, b) + 1e-12
    assert s >= min(a, b) - k / 4 - 1e-12
    if abs(a - b) >= k:
        assert s == min(a, b)
    assert smooth_min(a_, b_, 0.0)[0] == min(a, b)
