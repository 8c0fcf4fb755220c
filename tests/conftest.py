"""Shared, seeded fixtures: small clouds and meshes every test module can use.

All fixtures are deterministic (fixed seeds) and small (a few hundred points),
so tests that use them stay fast. Factories (``make_*``) are exposed as
fixtures too, for tests that need a variant (another size, another seed).
"""

from __future__ import annotations

import logging

import numpy as np
import pytest

from pcseg.io import Scan
from pcseg.parts import BODY_PART_IDS

SEED = 20261213


def make_body_cloud(
    n: int = 600, seed: int = SEED, height: float = 1.75, arms: str = "t"
) -> np.ndarray:
    """A crude standing person (Z up, metres, facing -Y): torso, head, two arms, two legs.

    Points are sampled in the volume of capsule-like limbs; the person's own
    left is +X. ``arms="t"`` is a T-pose (arms along X, about as wide as the
    body is tall), ``arms="down"`` hangs them beside the torso. Good enough
    for anything that needs a body-shaped, body-sized cloud (units and up-axis
    guesses, I/O round trips), not for segmentation quality.

    Returns
    -------
    points : (n, 3) float64
    """
    rng = np.random.default_rng(seed)
    s = height / 1.75
    if arms not in ("t", "down"):
        raise ValueError(f"arms should be 't' or 'down', is {arms!r}")
    hand = (0.75, 0.0, 1.42) if arms == "t" else (0.24, 0.0, 0.80)  # the left hand
    # segment endpoints (metres at 1.75 m) and radii: torso, head, arms, legs
    segments = [
        ((0.0, 0.0, 0.95), (0.0, 0.0, 1.45), 0.15),  # torso
        ((0.0, 0.0, 1.55), (0.0, 0.0, 1.70), 0.09),  # head
        ((0.20, 0.0, 1.42), hand, 0.05),  # left arm
        ((-0.20, 0.0, 1.42), (-hand[0], hand[1], hand[2]), 0.05),  # right arm
        ((0.10, 0.0, 0.90), (0.12, 0.0, 0.03), 0.07),  # left leg
        ((-0.10, 0.0, 0.90), (-0.12, 0.0, 0.03), 0.07),  # right leg
    ]
    weights = np.array([0.35, 0.08, 0.12, 0.12, 0.165, 0.165])
    which = rng.choice(len(segments), size=n, p=weights / weights.sum())
    points = np.empty((n, 3))
    for k, (a, b, r) in enumerate(segments):
        idx = np.flatnonzero(which == k)
        t = rng.random(len(idx))[:, None]
        offset = rng.normal(size=(len(idx), 3))
        offset *= (
            r * rng.random((len(idx), 1)) ** (1 / 3) / np.linalg.norm(offset, axis=1, keepdims=True)
        )
        points[idx] = np.asarray(a) + t * (np.asarray(b) - np.asarray(a)) + offset
    return points * s


def make_mesh(resolution: int = 8, radius: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """A small closed triangle mesh: Open3D's UV sphere.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    """
    import open3d as o3d

    mesh = o3d.geometry.TriangleMesh.create_sphere(radius=radius, resolution=resolution)
    return np.asarray(mesh.vertices).copy(), np.asarray(mesh.triangles, dtype=np.int64).copy()


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded random generator (the same stream in every test)."""
    return np.random.default_rng(SEED)


@pytest.fixture
def body_points() -> np.ndarray:
    """(600, 3) float64: a body-like cloud in metres, Z up, 1.75 m tall."""
    return make_body_cloud()


@pytest.fixture
def body_scan(body_points: np.ndarray) -> Scan:
    """The body cloud as a :class:`Scan` (points only)."""
    return Scan(points=body_points.copy())


@pytest.fixture
def body_labels(body_points: np.ndarray) -> np.ndarray:
    """(600,) int64: a label per body point, every body part id present, in no spatial order."""
    rng = np.random.default_rng(SEED + 1)
    labels = rng.integers(0, 12, size=len(body_points))
    labels[: len(BODY_PART_IDS) + 1] = np.arange(len(BODY_PART_IDS) + 1)
    return rng.permutation(labels)


@pytest.fixture
def sphere_mesh() -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3) float64, faces (m, 3) int64) of a small UV sphere (Open3D)."""
    return make_mesh()


@pytest.fixture
def mesh_scan(sphere_mesh: tuple[np.ndarray, np.ndarray]) -> Scan:
    """The small sphere as a :class:`Scan` with faces."""
    vertices, faces = sphere_mesh
    return Scan(points=vertices.copy(), faces=faces.copy())


@pytest.fixture(name="make_body_cloud")
def _make_body_cloud_fixture():
    """The :func:`make_body_cloud` factory (n, seed, height, arms)."""
    return make_body_cloud


@pytest.fixture(name="make_mesh")
def _make_mesh_fixture():
    """The :func:`make_mesh` factory (resolution, radius)."""
    return make_mesh


@pytest.fixture
def run_cli(capfd):
    """Run ``pcseg`` in-process: ``run_cli(["info", path]) -> (exit code, stdout, stderr)``.

    Output is captured at the file-descriptor level (so C++ messages from
    Open3D count too), and the root logger that ``main`` configures is put
    back afterwards (with the levels of pcseg's own loggers) so later tests
    do not log into a closed stream.
    """
    from pcseg.cli.main import OWN_LOGGERS, main

    def run(argv: list[str]) -> tuple[int, str, str]:
        root = logging.getLogger()
        handlers, level = root.handlers[:], root.level
        own = {name: logging.getLogger(name).level for name in OWN_LOGGERS}
        capfd.readouterr()
        try:
            code = main([str(a) for a in argv])
        finally:
            root.handlers[:] = handlers
            root.setLevel(level)
            for name, own_level in own.items():
                logging.getLogger(name).setLevel(own_level)
        out, err = capfd.readouterr()
        return code, out, err

    return run


@pytest.fixture(scope="module")
def xdisplay():
    """A display for real windows: the session's own, or a private Xvfb per test module.

    Yields the display name (``":N"``) the viewer tests pass to child processes.
    """
    from viewer.display import virtual_display

    with virtual_display() as name:
        yield name
