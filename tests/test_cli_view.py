"""``pcseg view``: screenshots, compare, argument errors and the no-display message."""

import os
import subprocess
import sys

import numpy as np
import pytest
from matplotlib import pyplot as plt
from test_viewer_picking import CliProcess, FakeInput  # real X input for the window

from pcseg.cli.main import main
from pcseg.cli.view import parse_size, sibling_landmarks
from pcseg.errors import InputError
from pcseg.io import Scan, write_labelled, write_landmarks
from pcseg.parts import BODY_PART_IDS, PALETTE
from viewer.colouring import BACKGROUND_RGB, TEXT_RGB


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A crude labelled person (parts 0..11 stacked as blobs) and its landmarks."""
    folder = tmp_path_factory.mktemp("view")
    rng = np.random.default_rng(4)
    labels = np.repeat(np.arange(12), 400)
    centres = np.c_[np.zeros(12), np.zeros(12), np.linspace(0.0, 1.7, 12)]
    centres[1:5, 0] = [-0.7, -0.4, 0.7, 0.4]  # arms out to the sides
    centres[1:5, 2] = 1.4
    points = centres[labels] + rng.normal(scale=0.05, size=(len(labels), 3))
    write_labelled(folder / "x.truth.ply", Scan(points=points), labels)
    write_labelled(folder / "k.ply", Scan(points=points), (labels * 5) % 12, label_kind="clusters")
    write_landmarks(folder / "x.landmarks.json", {"fp1": centres[1], "fp13": centres[10]})
    return folder


def _png(path):
    return np.round(plt.imread(path)[..., :3] * 255).astype(np.uint8)


def _count(image, rgb):
    return int(np.all(image == np.asarray(rgb, dtype=np.uint8), axis=-1).sum())


def test_parse_size_and_sibling_landmarks(files):
    assert parse_size("640x480", (1, 1)) == (640, 480)
    assert parse_size(None, (3, 4)) == (3, 4)
    for bad in ("640", "axb", "10x10", "640x480x3"):
        with pytest.raises(InputError):
            parse_size(bad, (1, 1))
    assert sibling_landmarks(files / "x.truth.ply") == files / "x.landmarks.json"
    assert sibling_landmarks(files / "k.ply") is None


def test_screenshot_shows_parts_legend_and_the_sibling_landmarks(xdisplay, files, capsys):
    out = files / "shot.png"
    assert (
        main(["view", str(files / "x.truth.ply"), "--screenshot", str(out), "--size", "640x480"])
        == 0
    )
    err = capsys.readouterr().err
    assert "x.landmarks.json" in err and f"wrote {out}" in err
    image = _png(out)
    assert image.shape == (480, 640, 3)
    for pid in (0, *BODY_PART_IDS):
        assert _count(image, PALETTE[pid]) > 40  # cloud (and legend swatches)
    assert _count(image, BACKGROUND_RGB) > 0.3 * 640 * 480
    with_marks = _count(image, TEXT_RGB)
    assert (
        main(
            [
                "view",
                str(files / "x.truth.ply"),
                "--screenshot",
                str(out),
                "--size",
                "640x480",
                "--no-landmarks",
            ]
        )
        == 0
    )
    assert _count(_png(out), TEXT_RGB) < with_marks  # the two names are gone


def test_compare_screenshot_has_a_result_on_each_side(xdisplay, files):
    out = files / "compare.png"
    assert (
        main(
            [
                "view",
                "--compare",
                str(files / "x.truth.ply"),
                str(files / "k.ply"),
                "--screenshot",
                str(out),
                "--size",
                "800x500",
            ]
        )
        == 0
    )
    image = _png(out)
    left, right = image[:, 250:400], image[:, 400:650]  # right of the legend
    coloured = [sum(_count(half, PALETTE[p]) for p in BODY_PART_IDS) for half in (left, right)]
    assert min(coloured) > 300, coloured


@pytest.mark.parametrize(
    "args, message",
    [
        (["view"], "nothing to show"),
        (["view", "A.ply", "--compare", "A.ply", "B.ply"], "not both"),
        (["view", "missing.ply", "--screenshot", "o.png"], "no such file"),
        (["view", "x.truth.ply", "--size", "12x12", "--screenshot", "o.png"], "--size"),
        (["view", "x.truth.ply", "--hks-scale", "9"], "--hks-scale"),
        (["view", "x.truth.ply", "--landmarks-b", "x.landmarks.json"], "--compare"),
        (["view", "x.truth.ply", "--screenshot", "x.truth.ply"], "is the input file"),
    ],
)
def test_bad_arguments_are_one_line_errors(files, capsys, monkeypatch, args, message):
    monkeypatch.chdir(files)
    before = (files / "x.truth.ply").read_bytes()
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pcseg view: error:") and message in err[0]
    assert (files / "x.truth.ply").read_bytes() == before


def _run(args, env):
    return subprocess.run(
        [sys.executable, "-m", "pcseg.cli.main", *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_without_a_display_the_window_is_refused_but_a_screenshot_works(files):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = _run(["view", str(files / "x.truth.ply")], env)
    assert result.returncode == 2
    errors = [ln for ln in result.stderr.splitlines() if "error" in ln]
    assert errors == [errors[0]] and errors[0].startswith("pcseg view: error: no display")
    assert "--screenshot" in errors[0] and "Traceback" not in result.stderr
    result = _run(["view", str(files / "x.truth.ply")], dict(env, DISPLAY=":987654"))
    assert result.returncode == 2 and "cannot open display ':987654'" in result.stderr
    # --screenshot needs no screen: the command makes itself a virtual display
    out = files / "headless.png"
    result = _run(
        ["view", str(files / "x.truth.ply"), "--screenshot", str(out), "--size", "320x240"], env
    )
    assert result.returncode == 0, result.stderr
    assert "started a virtual display" in result.stderr
    assert _count(_png(out), PALETTE[11]) > 10


def test_window_takes_keys_and_mouse_and_quits(xdisplay, files):
    proc = CliProcess(["view", str(files / "x.truth.ply"), "--size", "500x400"], xdisplay)
    fake = None
    try:
        proc.wait_for("window open: P parts")
        fake = FakeInput(xdisplay, size=(500, 400))
        fake.drag(250, 200, 400, 220)  # Open3D's own camera control turns the view
        for key, logged in (
            ("L", "landmarks hidden"),
            ("C", "the file's own colours"),
            ("P", "colouring: parts"),
            ("L", "landmarks shown"),
        ):
            fake.press(key)
            proc.wait_for(logged)
        fake.press("Q")
        assert proc.finish() == 0, proc.log
    finally:
        if fake is not None:
            fake.close()
        proc.finish(timeout=5)
