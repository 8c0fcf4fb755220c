"""The paper's user interaction: name landmarks by clicking them, in Table 1 order.

:class:`LandmarkPicker` is the bookkeeping (which landmark is next, pick,
skip, undo), pure Python; :class:`PickWindow` is the window around it: it
shows the prompt and the picked markers, turns a shift+click into a pick and
drives the camera itself (Open3D hands all mouse input to a window that
listens for clicks).
"""

from __future__ import annotations

import logging

import numpy as np

from pcseg.parts import LANDMARK_KEYS, LANDMARK_NAMES

from . import hud
from .camera import pick_point
from .colouring import MARKER_RGB, PENDING_RGB
from .overlay import Overlay, text_width
from .scene import Pane, ViewerWindow

__all__ = ["LandmarkPicker", "PickWindow", "PICK_HELP"]

log = logging.getLogger(__name__)

PICK_HELP = (
    "shift+click pick  N skip  U undo  Q save and quit  Esc cancel  "
    "drag rotate  ctrl+drag pan  wheel zoom"
)

# GLFW codes
_LEFT, _RIGHT, _MIDDLE = 0, 1, 2
_RELEASE, _PRESS = 0, 1
_SHIFT, _CTRL = 0x1, 0x2
_KEY_ESCAPE, _KEY_BACKSPACE, _KEY_ENTER = 256, 259, 257


class LandmarkPicker:
    """Which landmark is asked for next, and what has been picked.

    Parameters
    ----------
    keys : sequence of str, optional
        The landmarks to ask for, in order (default all 13, Table 1 order).
    initial : dict of str to (3,) float, optional
        Landmarks already known (e.g. pcseg's own); a pick replaces one, a
        skip keeps it.
    """

    def __init__(self, keys=LANDMARK_KEYS, initial: dict | None = None) -> None:
        keys = list(keys)
        unknown = [k for k in keys if k not in LANDMARK_NAMES]
        if unknown or not keys or len(set(keys)) != len(keys):
            from pcseg.errors import InputError

            raise InputError(
                f"landmarks to pick should be distinct keys among fp1..fp13, got {keys}"
            )
        self.keys = keys
        self.landmarks: dict[str, np.ndarray] = {
            k: np.asarray(v, dtype=np.float64) for k, v in (initial or {}).items()
        }
        self.indices: dict[str, int] = {}
        self.position = 0
        self._history: list[tuple[str, str, object, object]] = []

    @property
    def current(self) -> str | None:
        """The landmark asked for now, or None when every one has had its turn."""
        return self.keys[self.position] if self.position < len(self.keys) else None

    @property
    def done(self) -> bool:
        return self.current is None

    def pick(self, xyz: np.ndarray, index: int | None = None) -> str:
        """Record ``xyz`` (point ``index``) as the current landmark; move on."""
        key = self.current
        if key is None:
            raise IndexError("every landmark has been picked or skipped")
        self._history.append(("pick", key, self.landmarks.get(key), self.indices.get(key)))
        self.landmarks[key] = np.asarray(xyz, dtype=np.float64)
        if index is not None:
            self.indices[key] = int(index)
        self.position += 1
        return key

    def skip(self) -> str | None:
        """Leave the current landmark as it is (unset, or its initial value); move on."""
        key = self.current
        if key is not None:
            self._history.append(("skip", key, None, None))
            self.position += 1
        return key

    def undo(self) -> str | None:
        """Take back the last pick or skip; that landmark is asked for again."""
        if not self._history:
            return None
        action, key, old_xyz, old_index = self._history.pop()
        if action == "pick":
            if old_xyz is None:
                self.landmarks.pop(key, None)
            else:
                self.landmarks[key] = old_xyz
            if old_index is None:
                self.indices.pop(key, None)
            else:
                self.indices[key] = old_index
        self.position -= 1
        return key

    def prompt(self) -> str:
        """What the window asks for, e.g. ``"shift+click fp3 left_underarm (3 of 13)"``."""
        key = self.current
        if key is None:
            return f"all {len(self.keys)} done: Q saves and quits, U undoes the last"
        return f"shift+click {key} {LANDMARK_NAMES[key]} ({self.position + 1} of {len(self.keys)})"


class PickWindow(ViewerWindow):
    """A :class:`ViewerWindow` of one cloud where clicks name landmarks.

    Parameters
    ----------
    pane : Pane
        The cloud; its ``landmarks`` start the picker off.
    keys : sequence of str, optional
        Landmarks to ask for, in order.
    **kwargs
        Passed to :class:`ViewerWindow`.
    """

    warn_unlabelled = False  # picking on a raw scan is the usual case

    def __init__(self, pane: Pane, keys=LANDMARK_KEYS, radius_px: float = 8.0, **kwargs) -> None:
        self.picker = LandmarkPicker(keys, initial=pane.landmarks)
        self.radius_px = radius_px
        self.cancelled = False
        self._mouse = (0.0, 0.0)
        self._drag: str | None = None
        pane.landmarks = self.picker.landmarks
        self.help_text = PICK_HELP
        kwargs.setdefault("title", "pcseg pick")
        super().__init__([pane], **kwargs)
        self.vis.register_mouse_move_callback(self._on_move)
        self.vis.register_mouse_button_callback(self._on_button)

    # ----------------------------------------------------------------- overlay

    def compose_legend(self, ov: Overlay) -> list:
        """The landmark checklist (under the parts legend when the scan is labelled)."""
        rects = super().compose_legend(ov) if self.panes[0].labels is not None else []
        top = rects[-1][3] + 8 if rects else 10
        entries = []
        for key in self.picker.keys:
            mark = ">" if key == self.picker.current else " "
            rgb = MARKER_RGB if key in self.picker.landmarks else PENDING_RGB
            entries.append((rgb, f"{mark}{key:>4} {LANDMARK_NAMES[key]}"))
        done = sum(k in self.picker.landmarks for k in self.picker.keys)
        title = f"landmarks: {done} of {len(self.picker.keys)} set"
        return rects + [hud.legend(ov, title, entries, 10, top, self.text_scale)]

    def compose_extra(self, ov: Overlay, intrinsic: np.ndarray, extrinsic: np.ndarray) -> list:
        width = int(round(2 * intrinsic[0, 2] + 1))
        s = self.text_scale
        prompt = self.picker.prompt()
        left = 220 * s  # right of the legend
        big = 2 * s if text_width(prompt, 2 * s) + 2 * hud.PAD <= width - left - 10 else s
        u = max(left, int((width - text_width(prompt, big)) / 2))
        return [hud.text_box(ov, prompt, u, 10, big)]

    def _register_keys(self) -> None:
        super()._register_keys()
        for char, action in (("N", self.skip), ("U", self.undo), ("Q", self.close)):
            self.vis.register_key_callback(ord(char), self._wrap(action))
        self.vis.register_key_callback(_KEY_BACKSPACE, self._wrap(self.undo))
        self.vis.register_key_callback(_KEY_ENTER, self._wrap(self.close))
        self.vis.register_key_callback(_KEY_ESCAPE, self._wrap(self.cancel))

    @staticmethod
    def _wrap(action):
        def callback(_vis) -> bool:
            action()
            return False

        return callback

    # ----------------------------------------------------------------- actions

    def click(self, u: float, v: float) -> str | None:
        """Pick the visible point under window pixel ``(u, v)`` as the current landmark.

        Returns
        -------
        key : str or None
            The landmark picked, or None (nothing under the click, or all done).
        """
        if self.picker.done:
            return None
        pane = self.panes[0]
        intrinsic, extrinsic = self.camera()
        index = pick_point(pane.points, (u, v), intrinsic, extrinsic, self.radius_px)
        if index < 0:
            self.message = f"no point under the click at ({u:.0f}, {v:.0f}); try again"
            log.info("%s", self.message)
            self._refresh(force=True)
            return None
        key = self.picker.pick(pane.points[index], int(np.flatnonzero(pane.finite)[index]))
        self.message = ""
        log.info(
            "picked %s %s at %s",
            key,
            LANDMARK_NAMES[key],
            np.array2string(pane.points[index], precision=4),
        )
        self._landmarks_changed()
        return key

    def skip(self) -> None:
        key = self.picker.skip()
        if key is not None:
            log.info("skipped %s %s", key, LANDMARK_NAMES[key])
        self._landmarks_changed()

    def undo(self) -> None:
        key = self.picker.undo()
        if key is not None:
            log.info("undone: %s %s", key, LANDMARK_NAMES[key])
        self._landmarks_changed()

    def cancel(self) -> None:
        self.cancelled = True
        self.close()

    def _landmarks_changed(self) -> None:
        self.rebuild_markers()
        log.info("next: %s", self.picker.prompt())

    def on_open(self) -> None:
        log.info("window open; next: %s", self.picker.prompt())

    # ----------------------------------------------------------------- mouse

    def _on_move(self, _vis, x: float, y: float) -> bool:
        dx, dy = x - self._mouse[0], y - self._mouse[1]
        vc = self.vis.get_view_control()
        if self._drag == "rotate":
            vc.rotate(dx, dy)
        elif self._drag == "pan":
            vc.translate(-dx, dy)
        self._mouse = (x, y)
        return False

    def _on_button(self, _vis, button: int, action: int, mods: int) -> bool:
        if action == _RELEASE:
            self._drag = None
            return False
        if action != _PRESS:
            return False
        if button == _LEFT and mods & _SHIFT:
            self.click(*self._mouse)
        elif button == _LEFT and not mods & _CTRL:
            self._drag = "rotate"
        else:
            self._drag = "pan"
        return False
