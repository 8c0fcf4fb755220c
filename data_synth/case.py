"""One synthetic case: a posed body, its scan, true labels and landmarks; writing it out."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pcseg import io
from pcseg.errors import InputError

from ._random import substreams
from .anthropometry import BodyShape, shape_from
from .body import build_body
from .frames import OutputFrame
from .labels import label_points
from .landmarks import compute_landmarks
from .poses import POSES, pose_spec
from .scanner import BODY, FLOOR, OUTLIER, ScannerSettings, scan_mesh
from .surface import extract_mesh

__all__ = ["SynthCase", "generate_case", "write_case", "case_paths"]

log = logging.getLogger(__name__)

GENERATOR_VERSION = 1


@dataclass
class SynthCase:
    """A synthetic scan with its ground truth, all in output units and axes.

    Attributes
    ----------
    points : (n, 3) float64
        The scanned cloud.
    labels : (n,) int64
        True part id per point; 0 for floor and outliers.
    landmarks : dict of str to (3,) float64
        ``fp1`` ... ``fp13``.
    meta : dict
        JSON-ready description: pose, seed, units, up, up/forward/left
        vectors, stature, facing, shape, scanner settings, point counts.
    mesh_vertices : (v, 3) float64
    mesh_faces : (f, 3) int64
    mesh_labels : (v,) int64
        The body's surface mesh and its true parts.
    extras : dict
        For inspection: the canonical-frame ``body`` (skeleton, segments), the
        output ``frame`` and the jittered pose ``spec``.
    """

    points: np.ndarray
    labels: np.ndarray
    landmarks: dict
    meta: dict
    mesh_vertices: np.ndarray
    mesh_faces: np.ndarray
    mesh_labels: np.ndarray
    extras: dict = field(default_factory=dict, repr=False)


def _round(v: np.ndarray) -> list:
    return [round(float(x), 6) for x in v]


def generate_case(
    pose: str,
    seed: int,
    *,
    units: str = "m",
    up: str = "z",
    floor: bool = False,
    outliers: bool = False,
    n_cameras: int = 6,
    shape: BodyShape | dict | None = None,
    n_points: int | None = None,
    noise: float | None = None,
) -> SynthCase:
    """Generate one synthetic scanned person with true parts and landmarks.

    Parameters
    ----------
    pose : str
        One of :data:`data_synth.POSES`.
    seed : int
        Every random choice (shape, jitter, facing, cameras, noise) follows from it.
    units : {"m", "mm"}
    up : {"z", "y"}
    floor : bool
        Add floor points (label 0) under and around the feet.
    outliers : bool
        Add sparse stray points (label 0).
    n_cameras : int
        Depth cameras around the person (4 to 8), plus one above.
    shape : BodyShape or dict, optional
        Body-shape parameters to fix; the rest are drawn from the seed.
    n_points : int, optional
        Body points to keep (default: drawn between 30,000 and 70,000).
    noise : float, optional
        Depth noise as a fraction of stature (default: drawn, 0.0006-0.0015).

    Returns
    -------
    case : SynthCase
    """
    if pose not in POSES:
        raise InputError(f"unknown pose {pose!r}; choose one of {', '.join(POSES)}")
    if not (4 <= int(n_cameras) <= 8):
        raise InputError(f"n_cameras should be 4..8, is {n_cameras}")
    seed = int(seed)
    if seed < 0:
        raise InputError(f"seed should be a non-negative integer, is {seed}")
    rng = np.random.default_rng(seed)
    rng_body, rng_place, rng_scan, rng_settings = substreams(rng, 4)
    body_shape = shape_from(shape, rng_body)
    spec = pose_spec(pose, rng_body)
    body = build_body(body_shape, spec)
    vertices, faces = extract_mesh(body)
    mesh_labels = label_points(body, vertices)
    landmarks = compute_landmarks(body, vertices, faces, mesh_labels)

    drawn_points = int(rng_settings.integers(30_000, 70_001))
    drawn_noise = float(rng_settings.uniform(0.0006, 0.0015))
    settings = ScannerSettings(
        n_cameras=int(n_cameras),
        n_points=int(n_points) if n_points else drawn_points,
        noise=float(noise) if noise is not None else drawn_noise,
        floor=bool(floor),
        outliers=bool(outliers),
    )
    scan = scan_mesh(vertices, faces, settings, rng_scan, body_shape.stature_m)
    labels = np.zeros(len(scan.points), dtype=np.int64)
    on_body = scan.kind == BODY
    labels[on_body] = label_points(body, scan.surface[on_body])
    order = rng_scan.permutation(len(scan.points))

    facing = float(rng_place.uniform(0.0, 360.0))
    shift = rng_place.uniform(-0.3, 0.3, 2)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    origin = np.array([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2]])
    frame = OutputFrame(facing_deg=facing, origin=origin, shift=shift, units=units, up=up)

    up_vec = frame.vector([0.0, 0.0, 1.0])
    forward = frame.vector([0.0, 1.0, 0.0])
    meta = {
        "generator": "data_synth",
        "version": GENERATOR_VERSION,
        "pose": pose,
        "seed": seed,
        "units": units,
        "up": up,
        "up_vector": _round(up_vec),
        "forward_vector": _round(forward),
        "left_vector": _round(np.cross(up_vec, forward)),
        "facing_deg": round(facing, 4),
        "stature_m": body_shape.stature_m,
        "shape": body_shape.as_dict(),
        "floor": bool(floor),
        "outliers": bool(outliers),
        "floor_level": 0.0,
        "n_cameras": settings.n_cameras,
        "noise_sigma_m": round(settings.noise * body_shape.stature_m, 6),
        "n_points": int(len(scan.points)),
        "n_body_points": int(on_body.sum()),
        "n_floor_points": int((scan.kind == FLOOR).sum()),
        "n_outliers": int((scan.kind == OUTLIER).sum()),
        "n_mesh_vertices": int(len(vertices)),
    }
    return SynthCase(
        points=frame.points(scan.points[order]),
        labels=labels[order],
        landmarks={k: frame.points(v[None])[0] for k, v in landmarks.items()},
        meta=meta,
        mesh_vertices=frame.points(vertices),
        mesh_faces=faces,
        mesh_labels=mesh_labels,
        extras={"body": body, "frame": frame, "spec": spec},
    )


def case_paths(path: str | Path) -> dict[str, Path]:
    """The files of a case written at ``path`` (``NAME.ply``): input, truth, landmarks, mesh."""
    path = Path(path)
    if path.suffix.lower() != ".ply":
        path = path.with_name(path.name + ".ply")
    stem = path.name[: -len(path.suffix)]
    return {
        "input": path,
        "truth": path.with_name(f"{stem}.truth.ply"),
        "landmarks": path.with_name(f"{stem}.landmarks.json"),
        "mesh": path.with_name(f"{stem}.mesh.ply"),
    }


def write_case(case: SynthCase, path: str | Path, mesh: bool = False) -> dict:
    """Write a case: ``NAME.ply``, ``.truth.ply``, ``.landmarks.json`` [, ``.mesh.ply``].

    The input PLY holds only the geometry, as a scanner would write it;
    units, axes and labels are recorded only in the ground truth.

    Parameters
    ----------
    case : SynthCase
    path : path-like
        Where the input cloud goes (``NAME.ply``); the others go beside it.
    mesh : bool
        Also write the labelled body mesh.

    Returns
    -------
    entry : dict
        The case's ``index.json`` entry (file names relative to the folder).
    """
    paths = case_paths(path)
    name = paths["input"].name[: -len(".ply")]
    io.write_scan(paths["input"], io.Scan(points=case.points))
    io.write_labelled(
        paths["truth"],
        io.Scan(points=case.points),
        case.labels,
        label_kind="parts",
        comments=[
            f"data_synth pose {case.meta['pose']} seed {case.meta['seed']}",
            f"data_synth units {case.meta['units']} up {case.meta['up']}",
        ],
    )
    io.write_landmarks(paths["landmarks"], case.landmarks, extra={"meta": case.meta})
    entry = {
        "name": name,
        "input": paths["input"].name,
        "truth": paths["truth"].name,
        "landmarks": paths["landmarks"].name,
    }
    if mesh:
        io.write_labelled(
            paths["mesh"],
            io.Scan(points=case.mesh_vertices, faces=case.mesh_faces),
            case.mesh_labels,
            label_kind="parts",
        )
        entry["mesh"] = paths["mesh"].name
    entry.update(
        pose=case.meta["pose"],
        seed=case.meta["seed"],
        units=case.meta["units"],
        up=case.meta["up"],
        floor=case.meta["floor"],
        outliers=case.meta["outliers"],
        stature_m=case.meta["stature_m"],
        shape=case.meta["shape"],
    )
    return entry
