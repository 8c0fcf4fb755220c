"""From the canonical body frame to the output frame: facing, placement, up axis, units.

Canonical frame: metres, ``+z`` up, the person facing ``+y``, the floor at
``z = floor_z``. The output turns the person about the up axis to face
``facing_deg`` (measured in the horizontal plane from ``+x`` towards ``+y``
of the Z-up frame), puts the floor at height 0 and the body near the origin,
then optionally makes ``+y`` the up axis (a proper rotation:
``(x, y, z) -> (x, z, -y)``, so left stays left) and converts to millimetres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcseg.errors import InputError

__all__ = ["OutputFrame", "UNIT_SCALE", "UP_ROTATION"]

UNIT_SCALE = {"m": 1.0, "mm": 1000.0}

#: Z-up to the output's up convention (proper rotations, det +1).
UP_ROTATION = {
    "z": np.eye(3),
    "y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
}


@dataclass(frozen=True)
class OutputFrame:
    """A rigid placement plus unit scale from the canonical frame to the output.

    Attributes
    ----------
    facing_deg : float
        Direction the person faces, degrees in the Z-up horizontal plane from +x.
    origin : (3,) float
        Canonical point that lands at the output origin (the floor under the body).
    shift : (2,) float
        Horizontal offset of the body in the Z-up output, metres.
    units : {"m", "mm"}
    up : {"z", "y"}
    """

    facing_deg: float
    origin: np.ndarray
    shift: np.ndarray
    units: str = "m"
    up: str = "z"

    def __post_init__(self) -> None:
        if self.units not in UNIT_SCALE:
            raise InputError(f"units should be 'm' or 'mm', is {self.units!r}")
        if self.up not in UP_ROTATION:
            raise InputError(f"up should be 'z' or 'y', is {self.up!r}")

    @property
    def yaw(self) -> np.ndarray:
        """(3, 3) turn about +z that makes the canonical +y face ``facing_deg``."""
        angle = np.radians(self.facing_deg - 90.0)  # canonical faces +y (90 degrees)
        c, s = np.cos(angle), np.sin(angle)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) rotation from canonical to output axes."""
        return UP_ROTATION[self.up] @ self.yaw

    @property
    def scale(self) -> float:
        return UNIT_SCALE[self.units]

    def points(self, p: np.ndarray) -> np.ndarray:
        """Canonical points (n, 3), metres, to output coordinates (n, 3)."""
        p = np.asarray(p, dtype=np.float64)
        shift = np.array([self.shift[0], self.shift[1], 0.0])
        z_up = (p - self.origin) @ self.yaw.T + shift
        return (z_up @ UP_ROTATION[self.up].T) * self.scale

    def vector(self, v: np.ndarray) -> np.ndarray:
        """Canonical direction (3,) to output axes (unit length kept)."""
        return self.rotation @ np.asarray(v, dtype=np.float64)
