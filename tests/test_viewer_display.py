"""viewer.display: finding a display, a private Xvfb, and the no-display messages."""

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from matplotlib import pyplot as plt

from pcseg.io import Scan, write_labelled
from pcseg.parts import PALETTE
from viewer.display import DisplayError, display_answers, display_for, has_display, virtual_display

needs_xvfb = pytest.mark.skipif(shutil.which("Xvfb") is None, reason="Xvfb is not installed")


def test_has_display_reads_the_environment():
    assert has_display({"DISPLAY": ":3"})
    assert has_display({"WAYLAND_DISPLAY": "wayland-0"})
    assert not has_display({})
    assert not has_display({"DISPLAY": ""})


@needs_xvfb
def test_virtual_display_answers_while_open_and_restores_the_environment(monkeypatch):
    monkeypatch.setenv("DISPLAY", ":987654")
    assert not display_answers()  # nothing listens there
    with virtual_display() as name:
        assert os.environ["DISPLAY"] == name and name.startswith(":")
        assert display_answers()
    assert os.environ["DISPLAY"] == ":987654"
    assert not display_answers(name)  # the server is gone


def test_interactive_window_without_a_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(DisplayError, match="no display: pcseg view opens a window but DISPLAY"):
        with display_for(offscreen=False):
            pass
    monkeypatch.setenv("DISPLAY", ":987654")
    with pytest.raises(DisplayError, match="cannot open display ':987654'"):
        with display_for(offscreen=False, what="pcseg pick"):
            pass


@needs_xvfb
def test_offscreen_without_a_display_starts_xvfb(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with display_for(offscreen=True) as name:
        assert name.startswith(":") and display_answers()
    assert "DISPLAY" not in os.environ


def test_offscreen_without_display_or_xvfb_falls_back_to_egl(monkeypatch, tmp_path):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))  # no Xvfb on the PATH
    with display_for(offscreen=True) as name:
        assert name == "egl" and "DISPLAY" not in os.environ


def test_screenshot_with_neither_display_nor_xvfb_renders_through_egl(tmp_path):
    """The real renderer in a process that has no display and cannot find Xvfb."""
    labels = np.repeat(np.arange(12), 200)
    points = np.random.default_rng(0).normal(size=(len(labels), 3)) + labels[:, None] * [0, 0, 1]
    write_labelled(tmp_path / "c.ply", Scan(points=points), labels)
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["PATH"] = str(tmp_path)
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pcseg.cli.main",
            "view",
            str(tmp_path / "c.ply"),
            "--screenshot",
            str(tmp_path / "c.png"),
            "--size",
            "400x300",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    if result.returncode != 0 and "EGL" in result.stderr:
        pytest.skip(f"no EGL on this machine: {result.stderr.strip().splitlines()[-1]}")
    assert result.returncode == 0, result.stderr
    assert "rendering offscreen through EGL" in result.stderr
    image = np.round(plt.imread(tmp_path / "c.png")[..., :3] * 255).astype(np.uint8)
    assert image.shape == (300, 400, 3)
    for label in (1, 6, 11):
        assert np.all(image == PALETTE[label], axis=-1).sum() > 10
