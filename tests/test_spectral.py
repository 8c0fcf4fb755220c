"""Tests for pcseg.spectral: eigenpairs of L phi = lambda M phi and the SpectralBasis."""

from __future__ import annotations

import numpy as np
import pytest
from shapes import sphere_points

from pcseg.errors import InputError
from pcseg.laplacian import laplacian
from pcseg.spectral import SpectralBasis, eigenpairs


def test_sphere_spectrum_matches_theory():
    """Unit sphere: lambda = l(l+1) with multiplicity 2l+1 (0, 2 x3, 6 x5, 12 x7)."""
    L, M = laplacian(sphere_points(3000))
    evals, evecs = eigenpairs(L, M, 16)
    expected = np.repeat([0.0, 2.0, 6.0, 12.0], [1, 3, 5, 7])
    assert evals[0] == pytest.approx(0.0, abs=1e-6)
    assert np.allclose(evals[1:], expected[1:], rtol=0.05)
    gram = evecs.T @ (M @ evecs)
    assert np.allclose(gram, np.eye(16), atol=1e-6)
    assert np.all(np.diff(evals) >= -1e-9)
    # constant mode: phi_0 = 1/sqrt(area)
    assert np.allclose(evecs[:, 0], 1 / np.sqrt(M.diagonal().sum()), rtol=1e-4)


def test_eigenvalues_scale_with_inverse_square_of_units():
    pts = sphere_points(1200)
    b1 = SpectralBasis.from_points(pts, n_eigs=12)
    b2 = SpectralBasis.from_points(pts * 1000.0, n_eigs=12)
    assert np.allclose(b2.evals[1:] * 1e6, b1.evals[1:], rtol=1e-6)
    assert b2.area == pytest.approx(1e6 * b1.area, rel=1e-9)


def test_sign_convention_is_deterministic():
    pts = sphere_points(800)
    L, M = laplacian(pts)
    _, v1 = eigenpairs(L, M, 6)
    _, v2 = eigenpairs(L, M, 6)
    big = np.argmax(np.abs(v1), axis=0)
    assert np.all(v1[big, np.arange(6)] > 0)
    assert np.allclose(np.abs(v1[:, 0]), np.abs(v2[:, 0]))


def test_two_pieces_give_two_zero_eigenvalues():
    pts = np.vstack([sphere_points(700), sphere_points(500, 0.5, seed=1, centre=(5, 0, 0))])
    basis = SpectralBasis.from_points(pts, n_eigs=8)
    assert basis.n_components == 2
    assert basis.diagnostics["n_zero_eigenvalues"] == 2
    assert basis.evecs.shape == (len(pts), 8)


def test_n_eigs_out_of_range_is_refused():
    L, M = laplacian(sphere_points(200))
    with pytest.raises(InputError, match="n_eigs"):
        eigenpairs(L, M, 500)
    with pytest.raises(InputError, match="n_eigs"):
        eigenpairs(L, M, 0)


def test_from_points_caps_n_eigs_on_tiny_input():
    basis = SpectralBasis.from_points(sphere_points(60), n_eigs=100)
    assert len(basis.evals) == 58
