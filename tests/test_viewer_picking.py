"""viewer.picking and ``pcseg pick``: the paper's landmark clicking.

The end-to-end tests run ``pcseg pick`` in its own process on a private
Xvfb and drive it with real X input events (XTEST): pointer moves,
shift+clicks and keys, one after another as the window's log asks.
"""

import ctypes
import ctypes.util
import json
import os
import queue
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import data_synth
from pcseg.errors import InputError
from pcseg.io import read, read_landmarks
from pcseg.parts import LANDMARK_KEYS, LANDMARK_NAMES
from viewer import LandmarkPicker, Pane, PickWindow
from viewer.camera import pick_point, project
from viewer.colouring import MARKER_RGB, PENDING_RGB, TEXT_RGB
from viewer.scene import WINDOW_ORIGIN

SIZE = (800, 600)

# ----------------------------------------------------------------------------- picker


def test_picker_asks_in_table_1_order_and_records_picks():
    picker = LandmarkPicker()
    assert picker.keys == list(LANDMARK_KEYS)
    assert picker.current == "fp1"
    assert picker.prompt() == "shift+click fp1 left_hand (1 of 13)"
    assert picker.pick([1.0, 2.0, 3.0], index=7) == "fp1"
    assert picker.current == "fp2" and "left_elbow (2 of 13)" in picker.prompt()
    np.testing.assert_array_equal(picker.landmarks["fp1"], [1.0, 2.0, 3.0])
    assert picker.indices == {"fp1": 7}


def test_picker_skip_keeps_initial_values_and_undo_restores_them():
    picker = LandmarkPicker(["fp4", "fp13"], initial={"fp13": [0.0, 0.0, 1.5]})
    assert picker.skip() == "fp4"
    assert "fp4" not in picker.landmarks
    picker.pick([0.0, 0.1, 1.4], index=3)  # replaces the initial neck
    np.testing.assert_array_equal(picker.landmarks["fp13"], [0.0, 0.1, 1.4])
    assert picker.done and picker.current is None and "all 2 done" in picker.prompt()
    with pytest.raises(IndexError):
        picker.pick([0.0, 0.0, 0.0])
    assert picker.undo() == "fp13"
    np.testing.assert_array_equal(picker.landmarks["fp13"], [0.0, 0.0, 1.5])
    assert "fp13" not in picker.indices
    assert picker.undo() == "fp4" and picker.current == "fp4"
    assert picker.undo() is None


@pytest.mark.parametrize("keys", [[], ["fp1", "fp1"], ["fp14"], ["left_hand"]])
def test_picker_refuses_bad_key_lists(keys):
    with pytest.raises(InputError):
        LandmarkPicker(keys)


# ----------------------------------------------------------------------------- window


@pytest.fixture(scope="module")
def case_ply(tmp_path_factory):
    case = data_synth.generate_case("a_pose", seed=5, floor=True, n_points=20000)
    folder = tmp_path_factory.mktemp("pick")
    data_synth.write_case(case, folder / "case.ply")
    return folder / "case.ply", case


def _targets(path, size=SIZE):
    """The window's first camera, and for each true landmark its pixel and the point
    the picking rule takes there (-1: none)."""
    pane = Pane(read(path), path.name)
    window = PickWindow(pane, width=size[0], height=size[1], visible=False)
    try:
        intrinsic, extrinsic = window.camera()
        shot = window.snapshot()
    finally:
        window.destroy()
    return pane, intrinsic, extrinsic, shot


def test_click_picks_the_visible_point_and_the_prompt_moves_on(xdisplay, case_ply):
    path, case = case_ply
    pane = Pane(read(path), path.name)
    window = PickWindow(pane, width=SIZE[0], height=SIZE[1], visible=False)
    try:
        intrinsic, extrinsic = window.camera()
        first = window.snapshot()
        uv, _ = project(case.landmarks["fp1"], intrinsic, extrinsic)
        expected = pick_point(pane.points, uv[0], intrinsic, extrinsic, radius_px=8)
        assert expected >= 0
        assert window.click(*uv[0]) == "fp1"
        assert window.picker.current == "fp2"
        assert window.click(-50.0, -50.0) is None  # nothing there: still fp2
        assert "no point under the click" in window.message
        second = window.snapshot()
    finally:
        window.destroy()
    np.testing.assert_array_equal(window.picker.landmarks["fp1"], pane.points[expected])
    stature = np.ptp(case.points[case.labels > 0], axis=0).max()
    assert np.linalg.norm(window.picker.landmarks["fp1"] - case.landmarks["fp1"]) < 0.05 * stature
    # the prompt box (after the legend, help and any landmarks) is drawn in white text
    prompt_first, prompt_second = first.overlay_rects[-1], second.overlay_rects[-1]
    for shot, (u0, v0, u1, v1) in ((first, prompt_first), (second, prompt_second)):
        assert v0 < 20 and _is_text(shot.image[v0 : v1 + 1, u0 : u1 + 1]).sum() > 300
    # the checklist's fp1 swatch turned from pending to set
    counts = []
    for shot in (first, second):
        u0, v0, u1, v1 = shot.overlay_rects[0]
        panel = shot.image[v0 : v1 + 1, u0 : u1 + 1]
        counts.append(
            (
                np.all(panel == MARKER_RGB, axis=-1).sum(),
                np.all(panel == PENDING_RGB, axis=-1).sum(),
            )
        )
    (set_0, pending_0), (set_1, pending_1) = counts
    swatch = pending_0 / 13  # (marker white is also the text colour: count the change)
    assert swatch >= 100 and pending_0 - pending_1 == swatch and set_1 > set_0
    # the prompt changed text (fp1 left_hand -> fp2 left_elbow) and fp1 got a marker and name
    assert len(second.overlay_rects) == len(first.overlay_rects) + 3  # marker, name, message


def test_mouse_drag_turns_the_camera_and_shift_press_picks_under_the_pointer(xdisplay, case_ply):
    path, case = case_ply
    pane = Pane(read(path), path.name)
    window = PickWindow(pane, width=SIZE[0], height=SIZE[1], visible=False)
    try:
        start = window.camera()[1]
        # GLFW callbacks as the window gets them: move, press left, move, release
        window._on_move(None, 400.0, 300.0)
        window._on_button(None, 0, 1, 0)
        window._on_move(None, 480.0, 300.0)
        window._on_button(None, 0, 0, 0)
        turned = window.camera()[1]
        window._on_move(None, 600.0, 300.0)  # no button held: the camera stays
        assert np.allclose(window.camera()[1], turned)
        intrinsic, extrinsic = window.camera()
        uv, _ = project(case.landmarks["fp1"], intrinsic, extrinsic)
        window._on_move(None, *uv[0])
        window._on_button(None, 0, 1, 0x1)  # shift + left
        window._on_button(None, 0, 0, 0x1)
    finally:
        window.destroy()
    # a sideways drag turns the view about the screen's vertical: forward moves, down stays
    assert start[2, :3] @ turned[2, :3] < 0.995
    assert start[1, :3] @ turned[1, :3] > 0.99
    assert window.picker.indices.keys() == {"fp1"}
    stature = np.ptp(case.points[case.labels > 0], axis=0).max()
    assert np.linalg.norm(window.picker.landmarks["fp1"] - case.landmarks["fp1"]) < 0.05 * stature


def _is_text(image):
    return np.all(image == TEXT_RGB, axis=-1)


# ----------------------------------------------------------------------------- X input


class FakeInput:
    """Real X input events through the XTEST extension (libXtst)."""

    SHIFT = 0xFFE1

    def __init__(self, display: str, size=SIZE):
        self.size = size
        self.x11 = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
        self.xtst = ctypes.CDLL(ctypes.util.find_library("Xtst") or "libXtst.so.6")
        self.x11.XOpenDisplay.restype = ctypes.c_void_p
        self.x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        for name in ("XFlush", "XCloseDisplay"):
            getattr(self.x11, name).argtypes = [ctypes.c_void_p]
        self.x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
        self.x11.XKeysymToKeycode.restype = ctypes.c_ubyte
        self.x11.XSetInputFocus.argtypes = [
            ctypes.c_void_p,
            ctypes.c_ulong,
            ctypes.c_int,
            ctypes.c_ulong,
        ]
        self.xtst.XTestFakeMotionEvent.argtypes = [
            ctypes.c_void_p,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_ulong,
        ]
        for name in ("XTestFakeButtonEvent", "XTestFakeKeyEvent"):
            getattr(self.xtst, name).argtypes = [
                ctypes.c_void_p,
                ctypes.c_uint,
                ctypes.c_int,
                ctypes.c_ulong,
            ]
        self.dpy = self.x11.XOpenDisplay(display.encode())
        assert self.dpy, f"cannot open {display}"
        # no window manager: let the keyboard follow the pointer (PointerRoot)
        self.x11.XSetInputFocus(self.dpy, 1, 1, 0)
        self.x11.XFlush(self.dpy)

    def _key(self, keysym: int, down: bool) -> None:
        self.xtst.XTestFakeKeyEvent(self.dpy, self.x11.XKeysymToKeycode(self.dpy, keysym), down, 0)
        self.x11.XFlush(self.dpy)

    def move(self, u: int, v: int) -> None:
        """Put the pointer on window pixel ``(u, v)``."""
        self.xtst.XTestFakeMotionEvent(self.dpy, -1, WINDOW_ORIGIN[0] + u, WINDOW_ORIGIN[1] + v, 0)
        self.x11.XFlush(self.dpy)

    def drag(self, u0: int, v0: int, u1: int, v1: int, steps: int = 10) -> None:
        """Hold the left button from ``(u0, v0)`` to ``(u1, v1)`` (turns the camera)."""
        self.move(u0, v0)
        time.sleep(0.05)
        self.xtst.XTestFakeButtonEvent(self.dpy, 1, True, 0)
        for t in np.linspace(0.0, 1.0, steps):
            self.move(int(u0 + t * (u1 - u0)), int(v0 + t * (v1 - v0)))
            time.sleep(0.02)
        self.xtst.XTestFakeButtonEvent(self.dpy, 1, False, 0)
        self.x11.XFlush(self.dpy)

    def shift_click(self, u: int, v: int) -> None:
        self.move(u, v)
        time.sleep(0.05)
        self._key(self.SHIFT, True)
        self.xtst.XTestFakeButtonEvent(self.dpy, 1, True, 0)
        self.xtst.XTestFakeButtonEvent(self.dpy, 1, False, 0)
        self.x11.XFlush(self.dpy)
        self._key(self.SHIFT, False)

    def press(self, char: str) -> None:
        """Press a key with the pointer (and so the keyboard focus) on the window."""
        keysym = {"\x1b": 0xFF1B}.get(char, ord(char.lower()))
        self.move(self.size[0] // 2, self.size[1] // 2)
        time.sleep(0.05)
        self._key(keysym, True)
        self._key(keysym, False)

    def close(self) -> None:
        self.x11.XCloseDisplay(self.dpy)


class CliProcess:
    """``pcseg ARGS`` in its own process on ``display``, its log lines in a queue."""

    def __init__(self, args: list, display: str):
        env = dict(os.environ, DISPLAY=display)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "pcseg.cli.main", *args],
            stderr=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            text=True,
            env=env,
        )
        self.lines: queue.Queue = queue.Queue()
        self.log: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stderr:
            self.lines.put(line.rstrip("\n"))
        self.lines.put(None)

    def wait_for(self, text: str, timeout: float = 30.0) -> str:
        deadline = time.monotonic() + timeout
        while True:
            try:
                line = self.lines.get(timeout=max(0.01, deadline - time.monotonic()))
            except queue.Empty:
                message = f"no {text!r} in the log within {timeout} s: {self.log}"
                raise AssertionError(message) from None
            if line is None:
                raise AssertionError(f"pcseg ended before {text!r}: {self.log}")
            self.log.append(line)
            if text in line:
                return line

    def finish(self, timeout: float = 30.0) -> int:
        try:
            return self.proc.wait(timeout=timeout)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()


def test_pick_driven_by_clicks_writes_the_landmarks_json(xdisplay, case_ply, tmp_path):
    path, case = case_ply
    pane, intrinsic, extrinsic, _ = _targets(path)
    out = tmp_path / "picked.json"
    proc = CliProcess(
        ["pick", str(path), "-o", str(out), "--size", f"{SIZE[0]}x{SIZE[1]}"], xdisplay
    )
    fake = None
    expected = {}
    try:
        proc.wait_for("window open; next: shift+click fp1 left_hand (1 of 13)")
        fake = FakeInput(xdisplay)
        for n, key in enumerate(LANDMARK_KEYS, start=1):
            uv, _ = project(case.landmarks[key], intrinsic, extrinsic)
            u, v = (int(round(c)) for c in uv[0])
            index = pick_point(pane.points, (u, v), intrinsic, extrinsic, radius_px=8)
            if key == "fp12" or index < 0:  # the user skips one (and any not in view)
                fake.press("N")
                proc.wait_for(f"skipped {key}")
            else:
                fake.shift_click(u, v)
                proc.wait_for(f"picked {key} {LANDMARK_NAMES[key]}")
                expected[key] = int(np.flatnonzero(pane.finite)[index])
                if key == "fp3":  # a slip: take it back and click again
                    fake.press("U")
                    proc.wait_for("undone: fp3")
                    proc.wait_for("next: shift+click fp3 left_underarm (3 of 13)")
                    fake.shift_click(u, v)
                    proc.wait_for("picked fp3")
            following = LANDMARK_KEYS[n] if n < 13 else None
            proc.wait_for(f"next: shift+click {following}" if following else "all 13 done")
        fake.press("Q")
        assert proc.finish() == 0, proc.log
    finally:
        if fake is not None:
            fake.close()
        proc.finish(timeout=5)
    assert len(expected) >= 10 and "fp12" not in expected
    # the file is the landmarks JSON `pcseg segment --landmarks` reads
    landmarks = read_landmarks(out)
    assert list(landmarks) == [k for k in LANDMARK_KEYS if k in expected]
    scan = read(path)
    payload = json.loads(out.read_text())
    for key, index in expected.items():
        assert payload[key]["name"] == LANDMARK_NAMES[key]
        np.testing.assert_array_equal(landmarks[key], scan.points[index])
    assert payload["meta"]["point_index"] == expected
    stature = np.ptp(case.points[case.labels > 0], axis=0).max()
    for key in ("fp1", "fp4", "fp7", "fp9"):  # extremities: on the surface, near the truth
        if key in expected:
            assert np.linalg.norm(landmarks[key] - case.landmarks[key]) < 0.05 * stature


def test_pick_escape_writes_nothing_and_quitting_empty_is_an_error(xdisplay, case_ply, tmp_path):
    path, _ = case_ply
    out = tmp_path / "none.json"
    for key, code, text in (("\x1b", 1, "cancelled"), ("Q", 2, "no landmarks were picked")):
        proc = CliProcess(
            ["pick", str(path), "-o", str(out), "--size", "400x300", "--only", "fp1,fp4"], xdisplay
        )
        fake = None
        try:
            proc.wait_for("window open; next: shift+click fp1 left_hand (1 of 2)")
            fake = FakeInput(xdisplay, size=(400, 300))
            fake.press(key)
            assert proc.finish() == code
            proc.wait_for(text)
        finally:
            if fake is not None:
                fake.close()
            proc.finish(timeout=5)
        assert not out.exists()


def test_pick_without_a_display_says_so_in_one_line(tmp_path, case_ply):
    path, _ = case_ply
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run(
        [sys.executable, "-m", "pcseg.cli.main", "pick", str(path), "-o", str(tmp_path / "l.json")],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    lines = [ln for ln in result.stderr.splitlines() if ln.startswith("pcseg pick: error")]
    assert lines == [lines[0]] and "no display" in lines[0] and "DISPLAY" in lines[0]
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "l.json").exists()
