"""Signed distance functions of the body's primitives and their smooth union.

All functions take points as an ``(n, 3)`` float array and return ``(n,)``
signed distances (negative inside). The round cone (a tapered capsule: the
convex hull of two spheres) is exact; the ellipsoid uses the usual first-order
bound, which is exact on the surface and close near it, which is all marching
cubes and the labelling need.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RoundCone", "Ellipsoid", "smooth_min", "Primitive"]


@dataclass(frozen=True)
class RoundCone:
    """Convex hull of a sphere of radius ``ra`` at ``a`` and one of ``rb`` at ``b``.

    Attributes
    ----------
    a, b : (3,) float
        Axis end points, metres.
    ra, rb : float
        Radii at ``a`` and ``b``, metres.
    """

    a: np.ndarray
    b: np.ndarray
    ra: float
    rb: float

    def sdf(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of ``points`` (n, 3) to the surface; (n,) float."""
        a = np.asarray(self.a, dtype=np.float64)
        ba = np.asarray(self.b, dtype=np.float64) - a
        length = float(np.linalg.norm(ba))
        q = points - a
        if length < 1e-12:
            return np.linalg.norm(q, axis=1) - max(self.ra, self.rb)
        u = ba / length
        x = q @ u
        y = np.sqrt(np.maximum(np.einsum("ij,ij->i", q, q) - x * x, 0.0))
        sin = float(np.clip((self.ra - self.rb) / length, -0.999, 0.999))
        cos = float(np.sqrt(1.0 - sin * sin))
        along = x * cos - y * sin
        d_a = np.sqrt(np.maximum(x * x + y * y, 0.0)) - self.ra
        d_b = np.sqrt((x - length) ** 2 + y * y) - self.rb
        d_side = x * sin + y * cos - self.ra
        return np.where(along < 0.0, d_a, np.where(along > length * cos, d_b, d_side))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounding box ``(lo, hi)``, each (3,) float."""
        r = max(self.ra, self.rb)
        ends = np.stack([self.a, self.b])
        return ends.min(axis=0) - r, ends.max(axis=0) + r


@dataclass(frozen=True)
class Ellipsoid:
    """Ellipsoid with centre ``centre``, axes the columns of ``rotation``, semi-axes ``radii``.

    Attributes
    ----------
    centre : (3,) float
    rotation : (3, 3) float
        Orthonormal; column ``i`` is the direction of semi-axis ``radii[i]``.
    radii : (3,) float
        Semi-axis lengths, metres.
    """

    centre: np.ndarray
    rotation: np.ndarray
    radii: np.ndarray

    def sdf(self, points: np.ndarray) -> np.ndarray:
        """Approximate signed distance (exact on the surface); (n,) float."""
        inv = 1.0 / np.asarray(self.radii, dtype=np.float64)
        scaled = (points - self.centre) @ (self.rotation * inv)  # local coordinates / radii
        k0 = np.sqrt(np.einsum("ij,ij->i", scaled, scaled))
        scaled *= inv
        k1 = np.sqrt(np.einsum("ij,ij->i", scaled, scaled))
        return np.where(
            k1 > 1e-12, k0 * (k0 - 1.0) / np.maximum(k1, 1e-12), -1.0 / float(inv.max())
        )

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounding box ``(lo, hi)``, each (3,) float."""
        half = np.sqrt(((self.rotation * self.radii) ** 2).sum(axis=1))
        return self.centre - half, self.centre + half


Primitive = RoundCone | Ellipsoid


def smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Polynomial smooth minimum of two distance fields.

    Equal to ``min(a, b)`` where the fields differ by more than ``k``; inside
    that band it rounds the crease into a fillet of about ``k / 4`` depth, the
    concave blend of an armpit or crotch.

    Parameters
    ----------
    a, b : (n,) float
    k : float
        Blend width, metres; ``k <= 0`` gives the plain minimum.
    """
    if k <= 0:
        return np.minimum(a, b)
    h = np.maximum(k - np.abs(a - b), 0.0) / k
    return np.minimum(a, b) - h * h * k * 0.25
