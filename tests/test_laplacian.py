"""Tests for pcseg.laplacian: the properties a weak Laplacian and its mass matrix must have."""

from __future__ import annotations

import numpy as np
import pytest
from shapes import sphere_points, uv_sphere_mesh

from pcseg.errors import InputError
from pcseg.laplacian import laplacian


def _check_operator(L, M, n):
    assert L.shape == (n, n) and M.shape == (n, n)
    assert abs(L - L.T).max() < 1e-10 * abs(L).max()
    off = L.tocoo()
    off_vals = off.data[off.row != off.col]
    assert np.all(off_vals <= 1e-12)
    assert np.all(L.diagonal() > 0)
    assert np.allclose(np.asarray(L.sum(axis=1)).ravel(), 0, atol=1e-8 * L.diagonal().max())
    Mc = M.tocoo()
    assert np.all(Mc.row == Mc.col)  # diagonal
    assert np.all(M.diagonal() > 0)


def test_point_cloud_operator_properties_and_area():
    pts = sphere_points(2000, radius=2.0)
    L, M = laplacian(pts)
    _check_operator(L, M, len(pts))
    assert M.diagonal().sum() == pytest.approx(4 * np.pi * 4.0, rel=0.05)


def test_mesh_operator_properties_and_area():
    verts, faces = uv_sphere_mesh()
    L, M = laplacian(verts, faces)
    _check_operator(L, M, len(verts))
    assert M.diagonal().sum() == pytest.approx(4 * np.pi, rel=0.02)


def test_units_scale_operator():
    """Stiffness is scale-free in 3D; mass goes with the square of the scale."""
    pts = sphere_points(800)
    L1, M1 = laplacian(pts)
    L2, M2 = laplacian(pts * 1000.0)
    assert abs(L1 - L2).max() < 1e-6 * abs(L1).max()
    assert np.allclose(M2.diagonal(), 1e6 * M1.diagonal(), rtol=1e-6)


def test_nan_point_is_refused():
    pts = sphere_points(500)
    pts[17, 1] = np.nan
    with pytest.raises(InputError, match="non-finite"):
        laplacian(pts)


def test_duplicate_points_are_refused():
    pts = sphere_points(500)
    pts = np.vstack([pts, pts[:3]])
    with pytest.raises(InputError, match="duplicate"):
        laplacian(pts)


@pytest.mark.parametrize("bad", [np.zeros((10, 2)), np.zeros(30), np.zeros((3, 3))])
def test_bad_shapes_are_refused(bad):
    with pytest.raises(InputError):
        laplacian(bad)


def test_bad_faces_are_refused():
    verts, faces = uv_sphere_mesh(8, 12)
    with pytest.raises(InputError, match="outside"):
        laplacian(verts, faces + len(verts))
    with pytest.raises(InputError, match="shape"):
        laplacian(verts, faces[:, :2])


def test_operator_does_not_depend_on_where_the_cloud_sits():
    """robust-laplacian alone degrades far from the origin (sphere shifted by 5 radii:
    eigenvalues off by 8%); the wrapper centres the points, so a shift changes nothing."""
    pts = sphere_points(1500)
    L0, M0 = laplacian(pts)
    for shift in ([5.0, 0.0, 0.0], [1e3, -2e3, 3e3]):
        L, M = laplacian(pts + np.asarray(shift))
        assert abs(L - L0).max() < 1e-8 * abs(L0).max()
        assert np.allclose(M.diagonal(), M0.diagonal(), rtol=1e-8)
