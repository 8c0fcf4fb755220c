"""Scores of a labelling against ground truth (the metrics of SPEC.md).

Everything here is pure numpy: label arrays and coordinates in, numbers out.
Part ids are those of :mod:`pcseg.parts`; a baseline whose ids are clusters is
first mapped to parts with :func:`majority_mapping`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .errors import InputError
from .parts import BODY_PART_IDS, LANDMARK_KEYS, PART_NAMES

__all__ = [
    "majority_mapping",
    "apply_mapping",
    "per_part_iou",
    "boundary_distance",
    "swap_left_right",
    "landmark_errors",
    "Scores",
    "score_labels",
    "LEFT_RIGHT_SWAP",
]

#: label id -> the id of the same part on the other side.
LEFT_RIGHT_SWAP: dict[int, int] = {1: 3, 2: 4, 3: 1, 4: 2, 5: 7, 6: 8, 7: 5, 8: 6}


def _check_pair(pred: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pred = np.asarray(pred)
    truth = np.asarray(truth)
    if pred.ndim != 1 or truth.ndim != 1:
        raise InputError(f"labels should be 1-D, shapes are {pred.shape} and {truth.shape}")
    if pred.shape != truth.shape:
        raise InputError(
            f"prediction has {len(pred)} points, truth has {len(truth)}: "
            "they are not labellings of the same scan"
        )
    if len(pred) == 0:
        raise InputError("there are no points to score")
    return pred.astype(np.int64), truth.astype(np.int64)


def majority_mapping(clusters: np.ndarray, truth: np.ndarray) -> dict[int, int]:
    """Map each cluster id to the true part most of its points belong to.

    Parameters
    ----------
    clusters : (n,) int
        Cluster id per point (e.g. k-means 1..K).
    truth : (n,) int
        True part id per point.

    Returns
    -------
    mapping : dict of int to int
        Cluster id -> part id.
    """
    clusters, truth = _check_pair(clusters, truth)
    mapping: dict[int, int] = {}
    for cid in np.unique(clusters):
        parts, counts = np.unique(truth[clusters == cid], return_counts=True)
        mapping[int(cid)] = int(parts[np.argmax(counts)])
    return mapping


def apply_mapping(labels: np.ndarray, mapping: dict[int, int]) -> np.ndarray:
    """Relabel with ``mapping``; returns (n,) int64 (ids missing from it become 0)."""
    labels = np.asarray(labels, dtype=np.int64)
    out = np.zeros(len(labels), dtype=np.int64)
    if not mapping:
        return out
    keys = np.array(sorted(mapping), dtype=np.int64)
    values = np.array([mapping[k] for k in keys], dtype=np.int64)
    pos = np.clip(np.searchsorted(keys, labels), 0, len(keys) - 1)
    hit = keys[pos] == labels
    out[hit] = values[pos[hit]]
    return out


def per_part_iou(pred: np.ndarray, truth: np.ndarray, parts=BODY_PART_IDS) -> dict[int, float]:
    """Intersection over union of each part.

    Parameters
    ----------
    pred, truth : (n,) int
        Predicted and true part ids.
    parts : sequence of int
        Which part ids to score (default the 11 body parts).

    Returns
    -------
    iou : dict of int to float
        Part id -> IoU in [0, 1]; NaN where the part is in neither labelling.
    """
    pred, truth = _check_pair(pred, truth)
    iou = {}
    for pid in parts:
        p, t = pred == pid, truth == pid
        union = np.count_nonzero(p | t)
        iou[int(pid)] = np.count_nonzero(p & t) / union if union else float("nan")
    return iou


def boundary_distance(points: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest point of another true label.

    Parameters
    ----------
    points : (n, 3) float
        Coordinates.
    truth : (n,) int
        True label per point.

    Returns
    -------
    distance : (n,) float
        In the points' units; inf where the scan has a single label.
    """
    points = np.asarray(points, dtype=np.float64)
    truth = np.asarray(truth)
    distance = np.full(len(points), np.inf)
    for lid in np.unique(truth):
        inside = truth == lid
        if inside.all():
            continue
        tree = cKDTree(points[~inside])
        distance[inside], _ = tree.query(points[inside], k=1)
    return distance


def swap_left_right(labels: np.ndarray) -> np.ndarray:
    """The same labelling with every left part renamed right and vice versa; (n,) int64."""
    labels = np.asarray(labels, dtype=np.int64)
    out = labels.copy()
    for src, dst in LEFT_RIGHT_SWAP.items():
        out[labels == src] = dst
    return out


def landmark_errors(
    predicted: dict[str, np.ndarray], truth: dict[str, np.ndarray], height: float
) -> dict[str, float]:
    """Euclidean landmark error divided by body height.

    Parameters
    ----------
    predicted, truth : dict of str to (3,) float
        Landmark key -> position, same units.
    height : float
        Body height (stature) in those units.

    Returns
    -------
    errors : dict of str to float
        For each key present in both, distance / height.
    """
    if not height > 0:
        raise InputError(f"body height should be positive, is {height}")
    return {
        key: float(np.linalg.norm(np.asarray(predicted[key]) - np.asarray(truth[key])) / height)
        for key in LANDMARK_KEYS
        if key in predicted and key in truth
    }


@dataclass
class Scores:
    """The scores of one labelling against its truth.

    Attributes
    ----------
    accuracy : float
        Share of points with the true label (all points, background included).
    miou : float
        Mean IoU over the body parts present in prediction or truth.
    part_iou : dict of str to float
        Part name -> IoU (NaN where in neither).
    tolerant_accuracy : float
        Accuracy over points farther than the tolerance from a true boundary.
    left_right_correct : bool
        True unless swapping left and right parts would score better.
    landmark_error : dict of str to float
        Landmark key -> error / height (empty without landmarks).
    mapping : dict or None
        The cluster -> part mapping used for a cluster labelling.
    """

    accuracy: float
    miou: float
    part_iou: dict[str, float]
    tolerant_accuracy: float
    left_right_correct: bool
    landmark_error: dict[str, float] = field(default_factory=dict)
    mapping: dict[int, int] | None = None

    @property
    def median_landmark_error(self) -> float:
        values = list(self.landmark_error.values())
        return float(np.median(values)) if values else float("nan")

    def to_dict(self) -> dict:
        out = {
            "accuracy": self.accuracy,
            "miou": self.miou,
            "tolerant_accuracy": self.tolerant_accuracy,
            "left_right_correct": self.left_right_correct,
            "part_iou": self.part_iou,
            "landmark_error": self.landmark_error,
            "median_landmark_error": self.median_landmark_error,
        }
        if self.mapping is not None:
            out["mapping"] = {str(k): v for k, v in self.mapping.items()}
        return out


def score_labels(
    pred: np.ndarray,
    truth: np.ndarray,
    points: np.ndarray,
    height: float,
    *,
    clusters: bool = False,
    boundary_tolerance: float = 0.02,
    predicted_landmarks: dict[str, np.ndarray] | None = None,
    true_landmarks: dict[str, np.ndarray] | None = None,
) -> Scores:
    """Score a labelling with every metric of SPEC.md.

    Parameters
    ----------
    pred : (n,) int
        Predicted part ids (or cluster ids with ``clusters=True``).
    truth : (n,) int
        True part ids.
    points : (n, 3) float
        Coordinates (for the boundary tolerance).
    height : float
        Body height in the points' units.
    clusters : bool
        Map clusters to their majority true part first.
    boundary_tolerance : float
        Points within this fraction of ``height`` of a true boundary are left
        out of ``tolerant_accuracy``.
    predicted_landmarks, true_landmarks : dict of str to (3,) float, optional
        Landmarks to compare.

    Returns
    -------
    scores : Scores
    """
    pred, truth = _check_pair(pred, truth)
    points = np.asarray(points, dtype=np.float64)
    if points.shape != (len(truth), 3):
        raise InputError(f"points should have shape ({len(truth)}, 3), shape is {points.shape}")
    mapping = None
    if clusters:
        mapping = majority_mapping(pred, truth)
        pred = apply_mapping(pred, mapping)
    correct = pred == truth
    iou = per_part_iou(pred, truth)
    finite = np.all(np.isfinite(points), axis=1)
    far = np.zeros(len(truth), dtype=bool)
    far[finite] = boundary_distance(points[finite], truth[finite]) > boundary_tolerance * height
    swapped = swap_left_right(pred)
    landmarks = {}
    if predicted_landmarks and true_landmarks:
        landmarks = landmark_errors(predicted_landmarks, true_landmarks, height)
    iou_values = [v for v in iou.values() if not np.isnan(v)]
    return Scores(
        accuracy=float(correct.mean()),
        miou=float(np.mean(iou_values)) if iou_values else float("nan"),
        part_iou={PART_NAMES[k]: v for k, v in iou.items()},
        tolerant_accuracy=float(correct[far].mean()) if far.any() else float("nan"),
        left_right_correct=bool(correct.sum() >= np.count_nonzero(swapped == truth)),
        landmark_error=landmarks,
        mapping=mapping,
    )
