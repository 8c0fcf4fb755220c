"""Shapes shared by the test modules: a stick person of capsules, a sphere."""

import numpy as np

#: a stick person of capsules: (start, end, radius), metres, +z up.
SEGMENTS = [
    ((0, 0, 0.95), (0, 0, 1.45), 0.15),
    ((0, 0, 1.55), (0, 0, 1.65), 0.10),
    ((0, 0, 1.45), (0, 0, 1.55), 0.05),
    ((-0.1, 0, 0.9), (-0.12, 0, 0.08), 0.07),
    ((0.1, 0, 0.9), (0.12, 0, 0.08), 0.07),
    ((-0.18, 0, 1.4), (-0.75, 0, 1.4), 0.045),
    ((0.18, 0, 1.4), (0.75, 0, 1.4), 0.045),
]


def capsule_surface(n: int, segments=SEGMENTS, seed: int = 0) -> np.ndarray:
    """Points on the outer surface of a union of capsules (a stick person), shuffled."""
    rng = np.random.default_rng(seed)
    segs = [(np.array(a, float), np.array(b, float), r) for a, b, r in segments]
    area = np.array([2 * np.pi * r * np.linalg.norm(b - a) + 4 * np.pi * r * r for a, b, r in segs])
    counts = rng.multinomial(3 * n, area / area.sum())
    out = []
    for (a, b, r), c in zip(segs, counts, strict=True):
        ax = (b - a) / np.linalg.norm(b - a)
        d = rng.normal(size=(c, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        s = rng.uniform(0, 1, c)
        cap = rng.uniform(0, 1, c) < 4 * r / (4 * r + 2 * np.linalg.norm(b - a))
        radial = d - (d @ ax)[:, None] * ax
        radial /= np.linalg.norm(radial, axis=1, keepdims=True)
        p = a + s[:, None] * (b - a) + r * radial
        end = np.where((d @ ax)[:, None] > 0, b, a)
        p[cap] = (end + r * d)[cap]
        out.append(p)
    pts = np.concatenate(out)
    keep = np.ones(len(pts), dtype=bool)
    for a, b, r in segs:  # drop points inside another capsule
        t = np.clip((pts - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
        keep &= np.linalg.norm(pts - (a + t[:, None] * (b - a)), axis=1) >= r * (1 - 1e-9)
    pts = pts[keep]
    return pts[rng.permutation(len(pts))[:n]]


def sphere_points(
    n: int, radius: float = 1.0, seed: int = 0, centre=(0.0, 0.0, 0.0), noise: float = 0.1
) -> np.ndarray:
    rng = np.random.default_rng(seed)
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5**0.5) * i
    p = np.c_[np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)]
    p += rng.normal(0, noise / np.sqrt(n), p.shape)
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    return radius * p[rng.permutation(n)] + np.asarray(centre)


def uv_sphere_mesh(n_lat: int = 24, n_lon: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """A closed UV sphere: poles plus rings, triangulated."""
    lat = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    lon = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    ring = np.stack(
        [
            np.outer(np.sin(lat), np.cos(lon)),
            np.outer(np.sin(lat), np.sin(lon)),
            np.outer(np.cos(lat), np.ones(n_lon)),
        ],
        axis=-1,
    ).reshape(-1, 3)
    verts = np.vstack([[0, 0, 1], ring, [0, 0, -1]])
    faces = []
    idx = lambda r, c: 1 + r * n_lon + (c % n_lon)  # noqa: E731
    for c in range(n_lon):
        faces.append([0, idx(0, c), idx(0, c + 1)])
        faces.append([len(verts) - 1, idx(n_lat - 2, c + 1), idx(n_lat - 2, c)])
    for r in range(n_lat - 2):
        for c in range(n_lon):
            faces.append([idx(r, c), idx(r + 1, c), idx(r + 1, c + 1)])
            faces.append([idx(r, c), idx(r + 1, c + 1), idx(r, c + 1)])
    return verts, np.array(faces)
