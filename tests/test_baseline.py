"""The k-means baseline: the paper's Figure 9 comparison."""

import numpy as np
import pytest

from pcseg import io
from pcseg.baseline import KMeansSegmenter
from pcseg.cli.main import main
from pcseg.errors import InputError


def blobs(seed=0, n=300):
    rng = np.random.default_rng(seed)
    centres = np.array([[0, 0, 0], [5, 0, 0], [0, 5, 0], [0, 0, 5]], float)
    return np.concatenate([c + 0.2 * rng.standard_normal((n, 3)) for c in centres]), np.repeat(
        np.arange(4), n
    )


def test_kmeans_finds_separated_blobs_and_uses_ids_1_to_k():
    points, truth = blobs()
    model = KMeansSegmenter(n_clusters=4, random_state=0).fit(points)
    assert model.labels_.shape == (len(points),)
    assert set(np.unique(model.labels_)) == {1, 2, 3, 4}
    # each blob is one cluster
    for b in range(4):
        assert len(np.unique(model.labels_[truth == b])) == 1
    assert model.centers_.shape == (4, 3)


def test_kmeans_is_deterministic_for_a_seed_and_labels_nan_points_zero():
    points, _ = blobs()
    points[7] = np.nan
    a = KMeansSegmenter(n_clusters=4, random_state=3).fit(points).labels_
    b = KMeansSegmenter(n_clusters=4, random_state=3).fit(points).labels_
    assert np.array_equal(a, b)
    assert a[7] == 0 and np.all(np.delete(a, 7) > 0)


def test_kmeans_labels_permute_with_the_points():
    points, _ = blobs()
    perm = np.random.default_rng(1).permutation(len(points))
    a = KMeansSegmenter(n_clusters=4).fit(points).labels_
    b = KMeansSegmenter(n_clusters=4).fit(points[perm]).labels_
    # same partition (ids may be renamed)
    pairs = set(zip(a[perm].tolist(), b.tolist(), strict=True))
    assert len(pairs) == 4


def test_kmeans_needs_k_points():
    with pytest.raises(InputError, match="at least 10"):
        KMeansSegmenter(n_clusters=10).fit(np.random.default_rng(0).random((5, 3)))


def test_cli_baseline_writes_cluster_labels(tmp_path):
    points, _ = blobs(n=100)
    src = tmp_path / "in.ply"
    io.write_scan(src, io.Scan(points=points))
    out = tmp_path / "out.ply"
    assert main(["baseline", "kmeans", str(src), "-o", str(out), "--k", "4"]) == 0
    result = io.read(out)
    assert result.label_kind == "clusters"
    assert np.array_equal(result.points, points)
    assert set(np.unique(result.labels)) == {1, 2, 3, 4}
    assert result.colors is not None


def test_cli_baseline_refuses_to_overwrite_input(tmp_path, capsys):
    points, _ = blobs(n=50)
    src = tmp_path / "in.ply"
    io.write_scan(src, io.Scan(points=points))
    before = src.read_bytes()
    assert main(["baseline", "kmeans", str(src), "-o", str(src)]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err
    assert src.read_bytes() == before
