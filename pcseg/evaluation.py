"""Scoring files and whole data_synth datasets (the engine behind ``pcseg eval``).

A *method* is an estimator with ``fit(points, faces=None)``, a ``labels_``
array, a ``label_kind`` of ``"parts"`` or ``"clusters"`` and, optionally,
``landmarks_``: the k-means baseline and the segmenter share that face.
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from . import io
from .errors import InputError, ReadError
from .frame import UNIT_SCALES, guess_up_axis, robust_extent
from .metrics import Scores, score_labels
from .parts import BACKGROUND

__all__ = [
    "METHODS",
    "make_method",
    "body_height",
    "score_files",
    "CaseResult",
    "evaluate_dataset",
    "load_index",
    "summarise",
    "markdown_table",
]

log = logging.getLogger(__name__)

METHODS = ("segment", "kmeans")


def make_method(name: str, seed: int = 0):
    """Build a fresh estimator for ``name`` (``"segment"`` or ``"kmeans"``)."""
    if name == "kmeans":
        from .baseline import KMeansSegmenter

        return KMeansSegmenter(n_clusters=10, random_state=seed)
    if name == "segment":
        from .segmenter import Segmenter

        return Segmenter()
    raise InputError(f"unknown method {name!r}; choose from {', '.join(METHODS)}")


def body_height(truth_points: np.ndarray, truth_labels: np.ndarray, meta: dict | None) -> float:
    """Body height (stature) in the points' units.

    Parameters
    ----------
    truth_points : (n, 3) float
    truth_labels : (n,) int
    meta : dict or None
        Ground-truth metadata; its ``stature_m`` and ``units`` are used when present.

    Returns
    -------
    height : float
        Stature, else the trimmed extent of the body along its guessed up axis.
    """
    if meta and meta.get("stature_m") and meta.get("units") in UNIT_SCALES:
        return float(meta["stature_m"]) / UNIT_SCALES[meta["units"]]
    body = truth_points[(truth_labels != BACKGROUND) & np.all(np.isfinite(truth_points), axis=1)]
    if len(body) < 2:
        raise InputError("the ground truth has no body points to measure a height from")
    axis = "xyz".index(guess_up_axis(body))
    return float(robust_extent(body)[axis])


def _landmark_meta(path: Path | None) -> dict:
    if path is None:
        return {}
    try:
        payload = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return {}
    meta = payload.get("meta") if isinstance(payload, dict) else None
    return meta if isinstance(meta, dict) else {}


def _check_same_points(pred: io.Scan, truth: io.Scan) -> None:
    if pred.n_points != truth.n_points:
        raise InputError(
            f"{pred.path} has {pred.n_points} points but {truth.path} has {truth.n_points}: "
            "not the same scan"
        )
    a, b = pred.points, truth.points
    both = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
    scale = max(float(np.ptp(b[both], axis=0).max()) if both.any() else 1.0, 1e-12)
    if not np.allclose(a[both], b[both], rtol=0, atol=1e-5 * scale):
        raise InputError(
            f"{pred.path} and {truth.path} hold different points (or the same points in another "
            "order); a result must keep the input's point order"
        )


def score_files(
    pred_path: str | Path,
    truth_path: str | Path,
    *,
    pred_landmarks: str | Path | None = None,
    truth_landmarks: str | Path | None = None,
    clusters: bool | None = None,
) -> Scores:
    """Score a labelled PLY against a ground-truth PLY.

    Parameters
    ----------
    pred_path, truth_path : path
        Labelled PLYs of the same points in the same order.
    pred_landmarks, truth_landmarks : path, optional
        Landmark JSONs to compare.
    clusters : bool or None
        Treat the prediction's labels as clusters; None reads it from the file.
    """
    pred, truth = io.read(pred_path), io.read(truth_path)
    for scan in (pred, truth):
        if scan.labels is None:
            raise ReadError(f"{scan.path}: has no 'label' property; not a labelled result")
    _check_same_points(pred, truth)
    if clusters is None:
        clusters = pred.label_kind == "clusters"
    meta = _landmark_meta(Path(truth_landmarks)) if truth_landmarks else {}
    height = body_height(truth.points, truth.labels, meta)
    predicted = io.read_landmarks(pred_landmarks) if pred_landmarks else None
    true = io.read_landmarks(truth_landmarks) if truth_landmarks else None
    return score_labels(
        pred.labels,
        truth.labels,
        truth.points,
        height,
        clusters=clusters,
        predicted_landmarks=predicted,
        true_landmarks=true,
    )


# --------------------------------------------------------------------------- datasets


@dataclass
class CaseResult:
    """One method on one case: its scores, or why it failed."""

    case: str
    pose: str
    method: str
    seconds: float
    scores: Scores | None = None
    error: str | None = None
    output: str | None = None
    meta: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = {
            "case": self.case,
            "pose": self.pose,
            "method": self.method,
            "seconds": self.seconds,
            "error": self.error,
            "output": self.output,
        }
        if self.scores is not None:
            out.update(self.scores.to_dict())
        return out


def load_index(dataset: str | Path) -> tuple[Path, list[dict]]:
    """Read a data_synth ``index.json``; returns (dataset folder, case entries)."""
    dataset = Path(dataset)
    index = dataset / "index.json" if dataset.is_dir() else dataset
    if not index.exists():
        raise ReadError(f"{index}: no such file (is {dataset} a data_synth dataset?)")
    try:
        payload = json.loads(index.read_text(encoding="utf-8"))
        cases = payload["cases"]
        for entry in cases:
            entry["name"], entry["input"], entry["truth"]  # noqa: B018 - presence check
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ReadError(f"{index}: not a data_synth index ({exc})") from None
    if not cases:
        raise ReadError(f"{index}: lists no cases")
    return index.parent, cases


def _run_case(
    root: Path, entry: dict, method_name: str, out_dir: Path | None, seed: int
) -> CaseResult:
    name, pose = entry["name"], entry.get("pose", "?")
    start = time.perf_counter()
    try:
        scan = io.read(root / entry["input"])
        truth = io.read(root / entry["truth"])
        if truth.labels is None:
            raise ReadError(f"{truth.path}: has no 'label' property")
        landmarks_path = root / entry["landmarks"] if entry.get("landmarks") else None
        method = make_method(method_name, seed=seed)
        start = time.perf_counter()
        method.fit(scan.points, faces=scan.faces)
        seconds = time.perf_counter() - start
        labels = np.asarray(method.labels_)
        if labels.shape != (truth.n_points,):
            raise InputError(
                f"{method_name} returned {labels.shape} labels for {truth.n_points} points"
            )
        meta = _landmark_meta(landmarks_path)
        meta.update({k: entry[k] for k in ("units", "up", "stature_m") if k in entry})
        height = body_height(truth.points, truth.labels, meta)
        true_landmarks = io.read_landmarks(landmarks_path) if landmarks_path else None
        scores = score_labels(
            labels,
            truth.labels,
            truth.points,
            height,
            clusters=method.label_kind == "clusters",
            predicted_landmarks=getattr(method, "landmarks_", None),
            true_landmarks=true_landmarks,
        )
        output = None
        if out_dir is not None:
            target = out_dir / method_name / f"{name}.ply"
            target.parent.mkdir(parents=True, exist_ok=True)
            io.write_labelled(
                target,
                scan,
                labels,
                label_kind=method.label_kind,
                comments=[f"pcseg method {method_name}"],
            )
            output = str(target)
        return CaseResult(name, pose, method_name, seconds, scores=scores, output=output, meta=meta)
    except Exception as exc:  # one broken case is reported, never fatal to the run
        log.warning("%s (%s): %s failed: %s: %s", name, pose, method_name, type(exc).__name__, exc)
        return CaseResult(
            name,
            pose,
            method_name,
            time.perf_counter() - start,
            error=f"{type(exc).__name__}: {exc}",
        )


def evaluate_dataset(
    dataset: str | Path,
    methods: list[str],
    out_dir: str | Path | None = None,
    *,
    seed: int = 0,
    limit: int | None = None,
    progress: Callable[[int, int, CaseResult], None] | None = None,
) -> list[CaseResult]:
    """Run ``methods`` over every case of a dataset and score them.

    Parameters
    ----------
    dataset : path
        A data_synth folder (with ``index.json``) or the index itself.
    methods : list of str
        Method names (see :data:`METHODS`).
    out_dir : path, optional
        Where to write each prediction (``OUT/<method>/<case>.ply``).
    seed : int
        Seed for methods with randomness.
    limit : int, optional
        Score only the first ``limit`` cases.
    progress : callable, optional
        Called as ``progress(done, total, result)`` after each case.

    Returns
    -------
    results : list of CaseResult
    """
    root, cases = load_index(dataset)
    if limit is not None:
        cases = cases[:limit]
    out_dir = Path(out_dir) if out_dir is not None else None
    for name in methods:
        make_method(name, seed=seed)  # an unknown name fails before any work
    results: list[CaseResult] = []
    total = len(cases) * len(methods)
    for entry in cases:
        for method_name in methods:
            result = _run_case(root, entry, method_name, out_dir, seed)
            results.append(result)
            if progress is not None:
                progress(len(results), total, result)
    return results


def summarise(results: list[CaseResult]) -> dict:
    """Aggregate results per (method, pose) and per method overall.

    Returns
    -------
    summary : dict
        ``{method: {"overall": row, "poses": {pose: row}}}``; a row holds the
        means of accuracy, mIoU, tolerant accuracy and seconds, the median
        landmark error, the share of cases with left/right right, and counts.
    """
    summary: dict[str, dict] = {}
    for method in dict.fromkeys(r.method for r in results):
        mine = [r for r in results if r.method == method]
        poses = {
            pose: _row([r for r in mine if r.pose == pose])
            for pose in dict.fromkeys(r.pose for r in mine)
        }
        summary[method] = {"overall": _row(mine), "poses": poses}
    return summary


def _row(results: list[CaseResult]) -> dict:
    ok = [r for r in results if r.scores is not None]

    def mean(values):
        values = [v for v in values if v is not None and not np.isnan(v)]
        return float(np.mean(values)) if values else float("nan")

    lm = [v for r in ok for v in r.scores.landmark_error.values()]
    return {
        "cases": len(results),
        "failed": len(results) - len(ok),
        "accuracy": mean([r.scores.accuracy for r in ok]),
        "miou": mean([r.scores.miou for r in ok]),
        "tolerant_accuracy": mean([r.scores.tolerant_accuracy for r in ok]),
        "left_right_correct": mean([float(r.scores.left_right_correct) for r in ok]),
        "median_landmark_error": float(np.median(lm)) if lm else float("nan"),
        "seconds": mean([r.seconds for r in ok]),
    }


def _fmt(value: float, digits: int = 3) -> str:
    return "-" if value is None or np.isnan(value) else f"{value:.{digits}f}"


def markdown_table(summary: dict) -> str:
    """The per-posture and overall table, methods side by side, as markdown."""
    methods = list(summary)
    if not methods:
        return "(no results)\n"
    head = ["posture", "cases"]
    for m in methods:
        head += [f"{m} acc", f"{m} mIoU", f"{m} tol-acc", f"{m} L/R", f"{m} lm err", f"{m} s"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    poses = list(dict.fromkeys(p for m in methods for p in summary[m]["poses"]))
    rows = [(p, [summary[m]["poses"].get(p) for m in methods]) for p in poses]
    rows.append(("**overall**", [summary[m]["overall"] for m in methods]))
    for pose, per_method in rows:
        first = next(r for r in per_method if r is not None)
        cells = [pose, str(first["cases"])]
        for r in per_method:
            if r is None:
                cells += ["-"] * 6
                continue
            acc = _fmt(r["accuracy"]) + (f" ({r['failed']} failed)" if r["failed"] else "")
            cells += [
                acc,
                _fmt(r["miou"]),
                _fmt(r["tolerant_accuracy"]),
                _fmt(r["left_right_correct"], 2),
                _fmt(r["median_landmark_error"]),
                _fmt(r["seconds"], 2),
            ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
