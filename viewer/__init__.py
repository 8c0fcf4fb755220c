"""pcseg's viewer: segmentation results in an Open3D window, and landmark picking.

Everything is drawn by Open3D's legacy OpenGL window (it runs on Mesa's
software OpenGL under Xvfb, so screenshots and tests use the real viewer);
the legend, landmark names and prompts are flat geometry in front of the
scene (:mod:`viewer.overlay`).
"""

from .app import Rendering, pick_landmarks, render, show
from .display import DisplayError
from .picking import LandmarkPicker, PickWindow
from .scene import Pane, ViewerWindow

__all__ = [
    "Pane",
    "ViewerWindow",
    "PickWindow",
    "LandmarkPicker",
    "Rendering",
    "DisplayError",
    "render",
    "show",
    "pick_landmarks",
]
