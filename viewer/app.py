"""Entry points of the viewer: look at results, compare two, pick landmarks.

These open a display (the user's, or a private Xvfb for a screenshot), build
the window, run it or render it once, and tidy up. Reading files is the
caller's job (``pcseg.cli.view``, ``pcseg.cli.pick``).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from pcseg.parts import LANDMARK_KEYS

from .display import display_for
from .picking import PickWindow
from .scene import Pane, Rendering, ViewerWindow

__all__ = ["Rendering", "show", "render", "pick_landmarks"]

log = logging.getLogger(__name__)


def render(
    panes: list[Pane],
    screenshot: str | Path | None = None,
    size: tuple[int, int] = (1024, 768),
    keys: str = "",
    **options,
) -> Rendering:
    """Render the view of ``panes`` once, without anyone at the screen.

    Parameters
    ----------
    panes : list of Pane
        One cloud, or two side by side.
    screenshot : path-like, optional
        Also write the image here as PNG.
    size : (2,) int
        Width and height in pixels.
    keys : str
        Keys to press before rendering, as a user would (e.g. ``"H]]"``: HKS
        colouring two scales up; ``"L"``: hide landmarks).
    **options
        ``mode``, ``point_size``, ``text_scale`` of :class:`ViewerWindow`.

    Returns
    -------
    rendering : Rendering
    """
    with display_for(offscreen=True):
        window = ViewerWindow(panes, width=size[0], height=size[1], visible=False, **options)
        try:
            for char in keys:
                window.press(char)
            if screenshot is not None:
                window.save_screenshot(screenshot)
            return window.snapshot()
        finally:
            window.destroy()


def show(panes: list[Pane], size: tuple[int, int] = (1280, 900), **options) -> None:
    """Open the interactive window on the user's display until it is closed.

    Raises
    ------
    DisplayError
        There is no display.
    """
    with display_for(offscreen=False, hint="; --screenshot PNG renders without a screen"):
        window = ViewerWindow(panes, width=size[0], height=size[1], visible=True, **options)
        try:
            window.run()
        finally:
            window.destroy()


def pick_landmarks(
    pane: Pane,
    keys=LANDMARK_KEYS,
    size: tuple[int, int] = (1280, 900),
    **options,
) -> tuple[dict[str, np.ndarray], dict[str, int], bool]:
    """Let the user click landmarks on ``pane`` in the order of ``keys``.

    Parameters
    ----------
    pane : Pane
        The cloud; landmarks it carries are kept unless re-picked.
    keys : sequence of str
        Landmarks to ask for, in order (default Table 1's 13).
    size : (2,) int
        Window size in pixels.

    Returns
    -------
    landmarks : dict of str to (3,) float
        Every landmark known at the end (picked or carried over).
    indices : dict of str to int
        Input point index of each picked landmark.
    cancelled : bool
        The user pressed Esc (nothing should be written).
    """
    with display_for(offscreen=False, what="pcseg pick"):
        window = PickWindow(pane, keys=keys, width=size[0], height=size[1], visible=True, **options)
        try:
            window.run()
        finally:
            window.destroy()
    return dict(window.picker.landmarks), dict(window.picker.indices), window.cancelled
