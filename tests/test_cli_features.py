"""``pcseg features``: candidates JSON, figure, refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pcseg import io

data_synth = pytest.importorskip("data_synth")


@pytest.fixture(scope="module")
def case():
    return data_synth.generate_case("t_pose", 1, units="mm", up="y", floor=True, outliers=True)


@pytest.fixture(scope="module")
def scan_file(case, tmp_path_factory):
    path = tmp_path_factory.mktemp("features") / "scan.ply"
    io.write_scan(path, io.Scan(points=case.points))
    return path


def test_features_json_in_input_coordinates(case, scan_file, tmp_path, run_cli):
    out = tmp_path / "f.json"
    code, _, err = run_cli(["features", scan_file, "-o", out, "--target-points", "4000"])
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert doc["units"] == "mm" and doc["up_axis"] == "y"
    assert doc["n_points"] == len(case.points) and doc["n_body"] < doc["n_points"]  # floor dropped
    assert doc["parameters"]["k"] == 5 and doc["parameters"]["l"] == 50
    assert len(doc["times_m2"]) == 8
    cands = doc["candidates"]
    assert 5 <= len(cands) <= 60
    scores = [c["score"] for c in cands]
    assert scores == sorted(scores, reverse=True)
    pts = io.read(scan_file).points
    for c in cands:
        assert np.allclose(c["xyz"], pts[c["index"]])
        assert case.labels[c["index"]] > 0  # never on the floor or an outlier
        assert c["times"] and set(c["times"]) <= set(doc["times_m2"])
    # hands, feet and the top of the head are among the candidates
    head = case.points[case.labels == 11]
    top = head[np.argmax(np.linalg.norm(head - case.landmarks["fp13"], axis=1))]
    tips = np.array([case.landmarks[k] for k in ("fp1", "fp4", "fp7", "fp9")] + [top])
    xyz = np.array([c["xyz"] for c in cands])
    near = np.linalg.norm(tips[:, None] - xyz[None], axis=2).min(axis=1)
    assert np.sum(near < 0.05 * case.meta["stature_m"] * 1000) >= 4, near


def test_figure_and_options(scan_file, tmp_path, run_cli):
    out, fig = tmp_path / "f.json", tmp_path / "f.png"
    code, _, err = run_cli(
        [
            "features",
            scan_file,
            "-o",
            out,
            "--figure",
            fig,
            "--units",
            "mm",
            "--up",
            "y",
            "-k",
            "6",
            "-l",
            "30",
            "--n-times",
            "5",
            "--target-points",
            "3000",
            "--n-eigs",
            "50",
        ]
    )
    assert code == 0, err
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads(out.read_text())
    assert doc["parameters"]["k"] == 6 and doc["parameters"]["l"] == 30
    assert doc["parameters"]["n_eigs"] == 50 and len(doc["times_m2"]) == 5


def test_refusals(scan_file, tmp_path, run_cli):
    before = scan_file.read_bytes()
    code, _, err = run_cli(["features", scan_file, "-o", scan_file])
    assert code == 2 and "refusing to overwrite" in err
    assert scan_file.read_bytes() == before
    code, _, err = run_cli(["features", scan_file, "-o", tmp_path / "x.json", "--up", "w"])
    assert code == 2 and "up axis" in err
    code, _, err = run_cli(["features", tmp_path / "missing.ply", "-o", tmp_path / "x.json"])
    assert code == 2 and "pcseg features: error:" in err
    assert not (tmp_path / "x.json").exists()
