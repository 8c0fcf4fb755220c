"""``pcseg info``: what a scan file holds, as text and as JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pcseg import io
from pcseg.parts import PART_NAMES


@pytest.fixture
def labelled_file(tmp_path, body_scan, body_labels):
    return io.write_labelled(tmp_path / "labelled.ply", body_scan, body_labels)


def test_info_text_on_a_labelled_file(labelled_file, body_points, body_labels, run_cli):
    code, out, err = run_cli(["info", labelled_file])
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == f"file          {labelled_file}"
    assert lines[1] == f"points        {len(body_points)}"
    assert (
        "faces         0" in lines and "colours       yes" in lines and "normals       no" in lines
    )
    assert "units (guess) m" in lines and "up (guess)    z" in lines
    assert "labels        parts" in lines
    start = lines.index("labels        parts") + 1
    rows = [ln.split() for ln in lines[start:]]
    ids, counts = np.unique(body_labels, return_counts=True)
    assert rows == [[str(i), PART_NAMES[i], str(c)] for i, c in zip(ids, counts, strict=True)]
    lo = "[" + ", ".join(f"{v:.4g}" for v in body_points.min(axis=0)) + "]"
    assert f"bbox min      {lo}" in lines


def test_info_json_on_a_labelled_file(labelled_file, body_points, body_labels, run_cli):
    code, out, err = run_cli(["info", "--json", labelled_file])
    assert code == 0 and err == ""
    summary = json.loads(out)
    assert summary["file"] == str(labelled_file)
    assert summary["points"] == len(body_points) and summary["nonfinite_points"] == 0
    assert summary["faces"] == 0 and summary["colors"] is True and summary["normals"] is False
    np.testing.assert_array_equal(summary["bbox_min"], body_points.min(axis=0))
    np.testing.assert_array_equal(summary["bbox_max"], body_points.max(axis=0))
    np.testing.assert_allclose(summary["extent"], np.ptp(body_points, axis=0))
    assert summary["guessed_units"] == "m" and summary["guessed_up_axis"] == "z"
    assert summary["label_kind"] == "parts"
    assert summary["labels"] == {str(i): int(c) for i, c in enumerate(np.bincount(body_labels))}
    assert sum(summary["labels"].values()) == len(body_points)


def test_info_on_clusters(tmp_path, body_scan, run_cli):
    labels = np.arange(body_scan.n_points) % 15  # k-means with k = 15
    path = io.write_labelled(tmp_path / "k.ply", body_scan, labels, label_kind="clusters")
    code, out, _ = run_cli(["info", path])
    assert code == 0 and "labels        clusters" in out
    rows = [
        ln.split()
        for ln in out.splitlines()[out.splitlines().index("labels        clusters") + 1 :]
    ]
    assert rows == [[str(i), "cluster", "40"] for i in range(15)]
    assert "head" not in out  # cluster ids are not parts


def test_info_on_a_mesh_in_millimetres_y_up(tmp_path, body_points, run_cli):
    """Units and axes are guessed, never changed: the bounding box is the file's own."""
    points = body_points[:, [0, 2, 1]] * np.array([1000.0, 1000.0, -1000.0])  # Y up, millimetres
    faces = np.array([[0, 1, 2], [2, 3, 4]])
    path = io.write_scan(tmp_path / "mm.ply", io.Scan(points=points, faces=faces))
    code, out, err = run_cli(["info", "--json", path])
    assert code == 0 and err == ""
    summary = json.loads(out)
    assert summary["faces"] == 2 and "labels" not in summary
    assert summary["guessed_units"] == "mm" and summary["guessed_up_axis"] == "y"
    np.testing.assert_array_equal(summary["bbox_min"], points.min(axis=0))


def test_info_ignores_nonfinite_points_in_the_box(tmp_path, body_points, run_cli):
    points = body_points.copy()
    points[[5, 9]] = [np.nan, 1e9, np.inf]
    path = tmp_path / "nan.xyz"
    path.write_text("".join("%r %r %r\n" % tuple(map(float, p)) for p in points))
    code, out, err = run_cli(["info", "--json", path])
    assert code == 0 and len(err.splitlines()) == 1 and "dropping 2 of 600" in err
    summary = json.loads(out)
    assert summary["nonfinite_points"] == 2
    finite = np.delete(points, [5, 9], axis=0)
    np.testing.assert_array_equal(summary["bbox_max"], finite.max(axis=0))


def test_info_of_an_implausible_size_says_so(tmp_path, body_points, run_cli):
    path = io.write_scan(tmp_path / "tiny.ply", io.Scan(points=body_points * 1e-5))
    code, out, _ = run_cli(["info", path])
    assert code == 0 and "units (guess) unknown" in out
