"""pcseg: semantic segmentation of human body scans with heat kernels and geodesics."""

from __future__ import annotations

__version__ = "0.1.0"

from .errors import InputError, PcsegError, ReadError, WriteError
from .io import Scan, read, read_landmarks, write_labelled, write_landmarks
from .parts import LANDMARK_NAMES, PALETTE, PART_NAMES

__all__ = [
    "__version__",
    "Scan",
    "read",
    "write_labelled",
    "read_landmarks",
    "write_landmarks",
    "PART_NAMES",
    "LANDMARK_NAMES",
    "PALETTE",
    "PcsegError",
    "InputError",
    "ReadError",
    "WriteError",
]
