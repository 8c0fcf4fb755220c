"""data_synth.dataset: the plan spans every setting; the index matches the files."""

from __future__ import annotations

import json

import pytest

from data_synth import POSES, generate_dataset
from data_synth.dataset import plan_dataset
from pcseg import io
from pcseg.errors import InputError


def test_plan_spans_postures_shapes_and_scan_settings():
    plan = plan_dataset(60, seed=0)
    assert [p["name"] for p in plan[:2]] == ["case_000", "case_001"]
    assert {p["pose"] for p in plan[:11]} == set(POSES)
    for pose in POSES:
        mine = [p for p in plan if p["pose"] == pose]
        assert len(mine) >= 5
        assert len({p["units"] for p in mine}) == 2 and len({p["up"] for p in mine}) == 2
    for key in ("units", "up", "floor", "outliers"):
        assert len({p[key] for p in plan}) == 2, key
    assert {p["shape"]["sex"] for p in plan} == {"female", "male"}
    girth = [p["shape"]["girth"] for p in plan]
    assert min(girth) < 0.9 and max(girth) > 1.2
    assert {p["n_cameras"] for p in plan} == set(range(4, 9))
    assert len({p["seed"] for p in plan}) == 60
    assert plan_dataset(60, seed=0) == plan and plan_dataset(60, seed=1) != plan
    with pytest.raises(InputError):
        plan_dataset(0)


def test_generate_dataset_writes_an_index_of_relative_paths(tmp_path):
    calls = []
    index_path = generate_dataset(
        tmp_path / "ds", n=2, seed=4, progress=lambda i, n, name: calls.append((i, n, name))
    )
    assert index_path == tmp_path / "ds" / "index.json"
    index = json.loads(index_path.read_text())
    assert index["generator"] == "data_synth" and index["version"] == 1 and index["seed"] == 4
    assert calls == [(1, 2, "case_000"), (2, 2, "case_001")]
    plan = plan_dataset(2, seed=4)
    for entry, item in zip(index["cases"], plan, strict=True):
        assert entry["pose"] == item["pose"] and entry["seed"] == item["seed"]
        assert entry["units"] == item["units"] and entry["up"] == item["up"]
        assert entry["shape"]["sex"] == item["shape"]["sex"]
        assert 1.45 <= entry["stature_m"] <= 2.0
        truth = io.read(index_path.parent / entry["truth"])
        cloud = io.read(index_path.parent / entry["input"])
        assert truth.n_points == cloud.n_points and truth.labels is not None
        meta = json.loads((index_path.parent / entry["landmarks"]).read_text())["meta"]
        assert meta["units"] == entry["units"]
        assert "/" not in entry["input"]
