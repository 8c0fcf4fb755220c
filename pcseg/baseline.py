"""The paper's comparison method (its Figure 9): k-means on point coordinates.

An estimator in the scikit-learn manner, with the same face as the segmenter
so that the CLI and the evaluation treat both alike: parameters in
``__init__``, work in ``fit(points, faces=None)``, the result in ``labels_``.
Its labels are cluster ids 1..K, not parts (``label_kind = "clusters"``).
"""

from __future__ import annotations

import logging

import numpy as np
from sklearn.cluster import KMeans

from .checks import finite_point_mask

__all__ = ["KMeansSegmenter"]

log = logging.getLogger(__name__)


class KMeansSegmenter:
    """Cluster a scan's points into ``n_clusters`` groups by their coordinates.

    Parameters
    ----------
    n_clusters : int
        K; the paper uses 10.
    random_state : int or None
        Seed of the k-means initialisation.
    n_init : int
        Restarts of k-means; the best inertia wins.

    Attributes
    ----------
    labels_ : (n,) int64
        Cluster id 1..K per input point; 0 for points with NaN/inf coordinates.
    centers_ : (K, 3) float
        Cluster centres, in input coordinates.
    label_kind : str
        ``"clusters"``.
    """

    label_kind = "clusters"
    name = "kmeans"

    def __init__(self, n_clusters: int = 10, random_state: int | None = 0, n_init: int = 3):
        self.n_clusters = n_clusters
        self.random_state = random_state
        self.n_init = n_init

    def fit(self, points: np.ndarray, faces: np.ndarray | None = None) -> "KMeansSegmenter":
        """Cluster ``points`` (n, 3); ``faces`` is accepted and ignored."""
        points = np.asarray(points, dtype=np.float64)
        finite = finite_point_mask(points, min_points=self.n_clusters, what="k-means input")
        model = KMeans(
            n_clusters=self.n_clusters, n_init=self.n_init, random_state=self.random_state
        )
        cluster = model.fit_predict(points[finite])
        self.labels_ = np.zeros(len(points), dtype=np.int64)
        self.labels_[finite] = cluster + 1
        self.centers_ = model.cluster_centers_
        self.diagnostics_ = {"inertia": float(model.inertia_), "n_iter": int(model.n_iter_)}
        return self
