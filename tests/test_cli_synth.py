"""``pcseg synth``: one case, a dataset, previews, refusals."""

from __future__ import annotations

import json

import numpy as np

from pcseg import io
from pcseg.cli.main import main


def test_one_case_with_mesh_and_preview(tmp_path, capsys):
    out = tmp_path / "case.ply"
    code = main(
        [
            "synth",
            "--pose",
            "hands_joined",
            "--seed",
            "3",
            "-o",
            str(out),
            "--units",
            "mm",
            "--up",
            "y",
            "--floor",
            "--mesh",
            "--points",
            "8000",
            "--preview",
            str(tmp_path / "case.png"),
        ]
    )
    assert code == 0
    for name in ("case.ply", "case.truth.ply", "case.landmarks.json", "case.mesh.ply", "case.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert (tmp_path / "case.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    meta = json.loads((tmp_path / "case.landmarks.json").read_text())["meta"]
    assert meta["pose"] == "hands_joined" and meta["units"] == "mm" and meta["up"] == "y"
    assert meta["floor"] is True and meta["seed"] == 3
    truth = io.read(tmp_path / "case.truth.ply")
    assert (truth.labels == 0).sum() == meta["n_floor_points"] > 0
    # millimetres, Y up: the cloud is about stature*1000 tall along y
    extent = np.ptp(truth.points[truth.labels > 0], axis=0)
    assert abs(extent[1] - 1000 * meta["stature_m"]) < 60 * meta["stature_m"]
    assert "hands_joined" in capsys.readouterr().err


def test_existing_files_are_not_overwritten_without_force(tmp_path, capsys):
    scan = tmp_path / "mine.ply"
    scan.write_bytes(b"a real scan")
    args = ["synth", "--pose", "t_pose", "-o", str(scan), "--points", "4000", "--cameras", "4"]
    assert main(args) == 2
    assert "exists" in capsys.readouterr().err
    assert scan.read_bytes() == b"a real scan"
    assert not (tmp_path / "mine.truth.ply").exists()
    assert main(args + ["--force"]) == 0
    assert io.read(scan).n_points > 1000


def test_shape_options_are_applied(tmp_path, capsys):
    out = tmp_path / "tall.ply"
    assert (
        main(
            [
                "synth",
                "--pose",
                "t_pose",
                "-o",
                str(out),
                "--stature",
                "1.95",
                "--sex",
                "female",
                "--girth",
                "1.3",
                "--points",
                "5000",
                "--cameras",
                "4",
                "-q",
            ]
        )
        == 0
    )
    assert capsys.readouterr().err == ""
    meta = json.loads((tmp_path / "tall.landmarks.json").read_text())["meta"]
    assert meta["stature_m"] == 1.95 and meta["shape"]["sex"] == "female"
    assert meta["shape"]["girth"] == 1.3 and meta["n_cameras"] == 4


def test_dataset_index_and_refusal(tmp_path, capsys):
    out = tmp_path / "ds"
    previews = tmp_path / "previews"
    assert (
        main(
            [
                "synth",
                "--dataset",
                str(out),
                "--n",
                "2",
                "--seed",
                "5",
                "--preview-dir",
                str(previews),
            ]
        )
        == 0
    )
    index = json.loads((out / "index.json").read_text())
    assert index["generator"] == "data_synth" and index["seed"] == 5
    assert [c["name"] for c in index["cases"]] == ["case_000", "case_001"]
    for case in index["cases"]:
        for key in ("input", "truth", "landmarks"):
            assert (out / case[key]).exists()
        assert (previews / f"{case['name']}.png").exists()
    err = capsys.readouterr().err
    assert "2/2" in err
    # a non-empty folder is refused without --force, and left as it was
    before = sorted(p.name for p in out.iterdir())
    assert main(["synth", "--dataset", str(out), "--n", "1"]) == 2
    assert "not empty" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == before


def test_usage_errors(tmp_path, capsys):
    assert main(["synth", "--pose", "t_pose"]) == 2
    assert "-o" in capsys.readouterr().err
    assert main(["synth", "-o", str(tmp_path / "x.ply")]) == 2
    assert "--pose" in capsys.readouterr().err
    assert main(["synth", "--pose", "t_pose", "-o", str(tmp_path / "x.xyz")]) == 2
    assert ".ply" in capsys.readouterr().err
    assert main(["synth", "--pose", "t_pose", "-o", str(tmp_path / "missing" / "x.ply")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["synth", "--dataset", str(tmp_path / "d"), "--n", "0"]) == 2
    assert not (tmp_path / "d").exists()
