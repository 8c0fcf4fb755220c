"""The dataset runner and file scoring behind ``pcseg eval``."""

import json

import numpy as np
import pytest

from pcseg import io
from pcseg.cli.main import main
from pcseg.errors import InputError, ReadError
from pcseg.evaluation import body_height, evaluate_dataset, markdown_table, score_files, summarise


def stick_body(seed=0, n_per_part=150):
    """Eleven labelled blobs roughly where the parts of a standing person are (metres)."""
    rng = np.random.default_rng(seed)
    centres = {
        1: (0.75, 0, 1.4),
        2: (0.45, 0, 1.45),
        3: (-0.75, 0, 1.4),
        4: (-0.45, 0, 1.45),
        5: (0.12, 0, 0.25),
        6: (0.12, 0, 0.7),
        7: (-0.12, 0, 0.25),
        8: (-0.12, 0, 0.7),
        9: (0, 0, 0.95),
        10: (0, 0, 1.3),
        11: (0, 0, 1.65),
    }
    pts, labels = [], []
    for pid, c in centres.items():
        pts.append(np.array(c) + 0.05 * rng.standard_normal((n_per_part, 3)))
        labels.append(np.full(n_per_part, pid))
    return np.concatenate(pts), np.concatenate(labels)


def write_dataset(root, n_cases=2, corrupt=True):
    root.mkdir(parents=True)
    cases = []
    for i in range(n_cases):
        points, labels = stick_body(seed=i)
        name = f"case_{i:03d}"
        io.write_scan(root / f"{name}.ply", io.Scan(points=points))
        io.write_labelled(root / f"{name}.truth.ply", io.Scan(points=points), labels)
        io.write_landmarks(
            root / f"{name}.landmarks.json",
            {"fp13": np.array([0, 0, 1.5])},
            extra={"meta": {"units": "m", "stature_m": 1.75}},
        )
        cases.append(
            {
                "name": name,
                "input": f"{name}.ply",
                "truth": f"{name}.truth.ply",
                "landmarks": f"{name}.landmarks.json",
                "pose": ["t_pose", "sitting"][i % 2],
                "units": "m",
                "up": "z",
                "stature_m": 1.75,
            }
        )
    if corrupt:
        (root / "bad.ply").write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 10\n")
        cases.append({"name": "bad", "input": "bad.ply", "truth": "bad.ply", "pose": "squat"})
    (root / "index.json").write_text(json.dumps({"generator": "test", "cases": cases}))
    return root


def test_dataset_runner_survives_a_corrupt_case(tmp_path):
    root = write_dataset(tmp_path / "ds")
    results = evaluate_dataset(root, ["kmeans"], tmp_path / "out")
    assert len(results) == 3
    good = [r for r in results if r.error is None]
    bad = [r for r in results if r.error is not None]
    assert len(good) == 2 and len(bad) == 1 and bad[0].case == "bad"
    # k-means with K=10 on 11 separated blobs: at most one part merged away
    assert all(r.scores.accuracy > 0.85 for r in good)
    assert (tmp_path / "out" / "kmeans" / "case_000.ply").exists()
    summary = summarise(results)
    assert summary["kmeans"]["overall"]["failed"] == 1
    table = markdown_table(summary)
    assert "| squat |" in table and "1 failed" in table and "**overall**" in table


def test_cli_eval_dataset_writes_table_results_and_figure(tmp_path, capsys):
    root = write_dataset(tmp_path / "ds")
    out = tmp_path / "eval"
    assert main(["eval", "--dataset", str(root), "--method", "kmeans", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "| posture |" in printed and "t_pose" in printed and "sitting" in printed
    payload = json.loads((out / "results.json").read_text())
    assert len(payload["cases"]) == 3
    assert payload["summary"]["kmeans"]["overall"]["cases"] == 3
    png = (out / "comparison.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert (out / "table.md").read_text() in printed


def test_score_files_and_cli_single_file(tmp_path, capsys):
    points, labels = stick_body()
    scan = io.Scan(points=points)
    truth = io.write_labelled(tmp_path / "gt.ply", scan, labels)
    pred_labels = labels.copy()
    pred_labels[labels == 1] = 3
    pred = io.write_labelled(tmp_path / "pred.ply", scan, pred_labels)
    scores = score_files(pred, truth)
    assert scores.accuracy == pytest.approx(10 / 11)
    assert scores.part_iou["left_lower_arm"] == 0.0
    assert main(["eval", str(pred), "--truth", str(truth), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["accuracy"] == pytest.approx(10 / 11)


def test_cluster_files_are_mapped_to_parts(tmp_path):
    points, labels = stick_body()
    scan = io.Scan(points=points)
    truth = io.write_labelled(tmp_path / "gt.ply", scan, labels)
    pred = io.write_labelled(tmp_path / "km.ply", scan, labels + 40, label_kind="clusters")
    scores = score_files(pred, truth)
    assert scores.accuracy == 1.0 and scores.mapping[41] == 1


def test_point_count_or_order_mismatch_is_a_clear_error(tmp_path, capsys):
    points, labels = stick_body()
    truth = io.write_labelled(tmp_path / "gt.ply", io.Scan(points=points), labels)
    short = io.write_labelled(tmp_path / "short.ply", io.Scan(points=points[:-1]), labels[:-1])
    perm = np.random.default_rng(0).permutation(len(points))
    shuffled = io.write_labelled(tmp_path / "shuf.ply", io.Scan(points=points[perm]), labels[perm])
    with pytest.raises(InputError, match="not the same scan"):
        score_files(short, truth)
    with pytest.raises(InputError, match="order"):
        score_files(shuffled, truth)
    assert main(["eval", str(short), "--truth", str(truth)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_unlabelled_prediction_is_refused(tmp_path):
    points, labels = stick_body()
    truth = io.write_labelled(tmp_path / "gt.ply", io.Scan(points=points), labels)
    raw = io.write_scan(tmp_path / "raw.ply", io.Scan(points=points))
    with pytest.raises(ReadError, match="no 'label'"):
        score_files(raw, truth)


def test_body_height_prefers_metadata():
    points, labels = stick_body()
    assert body_height(points * 1000, labels, {"stature_m": 1.8, "units": "mm"}) == pytest.approx(
        1800
    )
    measured = body_height(points, labels, None)
    assert 1.3 < measured < 1.8


def test_missing_dataset_is_a_read_error(tmp_path, capsys):
    assert main(["eval", "--dataset", str(tmp_path / "nowhere")]) == 2
    assert "no such file" in capsys.readouterr().err
