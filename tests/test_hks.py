"""Tests for pcseg.hks: diffusion times, HKS (eq. 4/10) and its normalisation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from shapes import sphere_points

from pcseg.errors import InputError
from pcseg.hks import diffusion_times, heat_kernel_signature, heat_trace, normalize_hks
from pcseg.spectral import SpectralBasis


def ellipsoid_points(n: int, axes=(0.3, 0.5, 1.0), seed: int = 0) -> np.ndarray:
    return sphere_points(n, seed=seed, noise=0.05) * np.asarray(axes)


@pytest.fixture(scope="module")
def ellipsoid_basis():
    pts = ellipsoid_points(2500)
    return pts, SpectralBasis.from_points(pts, n_eigs=40)


def test_diffusion_times_span_the_spectrum():
    evals = np.array([0.0, 2.0, 3.0, 10.0, 50.0])
    t = diffusion_times(evals, 5)
    assert t[0] == pytest.approx(4 * np.log(10) / 50.0)
    assert t[-1] == pytest.approx(4 * np.log(10) / 2.0)
    assert np.allclose(np.diff(np.log(t)), np.log(t[1] / t[0]))
    # units: eigenvalues / s^2 -> times * s^2
    assert np.allclose(diffusion_times(evals / 1e6, 5), t * 1e6)
    assert diffusion_times(evals, 1).shape == (1,)


def test_diffusion_times_refuse_bad_input():
    with pytest.raises(InputError):
        diffusion_times(np.zeros(5))
    with pytest.raises(InputError):
        diffusion_times(np.array([0.0, 1.0, np.nan]))
    with pytest.raises(InputError):
        diffusion_times(np.array([0.0, 1.0, 2.0]), t_min=3.0, t_max=1.0)


def test_hks_matches_the_sum_of_eq_4():
    rng = np.random.default_rng(1)
    evals = np.sort(rng.uniform(0, 10, 6))
    evecs = rng.normal(size=(20, 6))
    times = np.array([0.1, 1.0])
    hks = heat_kernel_signature(evals, evecs, times)
    x = 7
    direct = [sum(np.exp(-evals[i] * t) * evecs[x, i] ** 2 for i in range(6)) for t in times]
    assert hks.shape == (20, 2)
    assert np.allclose(hks[x], direct)
    with pytest.raises(InputError):
        heat_kernel_signature(evals, evecs[:, :4], times)
    with pytest.raises(InputError):
        heat_kernel_signature(evals, evecs, np.array([-1.0]))


def test_heat_trace_is_the_mass_weighted_sum(ellipsoid_basis):
    _, b = ellipsoid_basis
    times = diffusion_times(b.evals, 6)
    hks = heat_kernel_signature(b.evals, b.evecs, times)
    assert np.allclose(b.mass @ hks, heat_trace(b.evals, times), rtol=1e-8)
    norm = normalize_hks(hks, b.evals, times, b.area)
    assert np.allclose(b.mass @ norm / b.area, 1.0)


def test_normalised_hks_is_unit_free(ellipsoid_basis):
    pts, b = ellipsoid_basis
    b_mm = SpectralBasis.from_points(pts * 1000.0, n_eigs=40)
    t = diffusion_times(b.evals, 6)
    t_mm = diffusion_times(b_mm.evals, 6)
    assert np.allclose(t_mm, t * 1e6, rtol=1e-6)
    h = normalize_hks(heat_kernel_signature(b.evals, b.evecs, t), b.evals, t, b.area)
    h_mm = normalize_hks(
        heat_kernel_signature(b_mm.evals, b_mm.evecs, t_mm), b_mm.evals, t_mm, b_mm.area
    )
    assert np.allclose(h, h_mm, rtol=1e-5)


def test_hks_is_largest_at_the_poles_of_an_ellipsoid(ellipsoid_basis):
    """The sharp ends (long axis) keep the most heat at small t; the flat middle least."""
    pts, b = ellipsoid_basis
    t = diffusion_times(b.evals, 4)
    h = heat_kernel_signature(b.evals, b.evecs, t)[:, 0]
    tip = np.argmax(np.abs(pts[:, 2]))
    waist = np.argmin(np.abs(pts[:, 2]) + np.abs(pts[:, 0]))  # on the flat side
    assert h[tip] > np.quantile(h, 0.98)
    assert h[waist] < np.median(h)


def test_sphere_hks_is_constant():
    pts = ellipsoid_points(2000, axes=(1.0, 1.0, 1.0))
    b = SpectralBasis.from_points(pts, n_eigs=30)
    t = diffusion_times(b.evals, 4)
    h = normalize_hks(heat_kernel_signature(b.evals, b.evecs, t), b.evals, t, b.area)
    assert np.quantile(np.abs(h - 1.0), 0.9) < 0.05


@settings(max_examples=6, deadline=None, phases=[Phase.generate])
@given(
    log_scale=st.floats(-3.0, 3.0),
    angles=st.tuples(*[st.floats(-180.0, 180.0)] * 3),
    shift=st.tuples(*[st.floats(-1e3, 1e3)] * 3),
    seed=st.integers(0, 2**16),
)
def test_normalised_hks_ignores_rigid_motion_scale_and_order(log_scale, angles, shift, seed):
    """Property: HKS of the transformed cloud, at the permuted points, is the same field."""
    from scipy.spatial.transform import Rotation

    pts = ellipsoid_points(900, axes=(0.35, 0.6, 1.0), seed=1)
    b = SpectralBasis.from_points(pts, n_eigs=25)
    t = diffusion_times(b.evals, 4)
    h = normalize_hks(heat_kernel_signature(b.evals, b.evecs, t), b.evals, t, b.area)

    s = 10.0**log_scale
    rot = Rotation.from_euler("zyx", angles, degrees=True).as_matrix()
    perm = np.random.default_rng(seed).permutation(len(pts))
    moved = (pts[perm] @ rot.T) * s + np.asarray(shift) * s
    b2 = SpectralBasis.from_points(moved, n_eigs=25)
    assert np.allclose(b2.evals[1:] * s * s, b.evals[1:], rtol=1e-4)
    t2 = diffusion_times(b2.evals, 4)
    assert np.allclose(t2, t * s * s, rtol=1e-4)
    h2 = normalize_hks(heat_kernel_signature(b2.evals, b2.evecs, t2), b2.evals, t2, b2.area)
    assert np.allclose(h2, h[perm], rtol=1e-3)
