"""The Open3D window: one or two clouds, colour modes, landmarks, overlay, keys.

Built on the legacy ``VisualizerWithKeyCallback`` (OpenGL through GLFW), the
one Open3D window that runs on Mesa's software OpenGL under Xvfb; this Open3D
build's ``gui``/``O3DVisualizer`` windows need Vulkan. Points and overlay are
drawn unlit, so a screenshot shows the palette colours exactly.

Two panes (``--compare``) are drawn side by side along the camera's right
axis and moved back beside each other whenever the camera turns, so one
mouse drag turns both views alike (linked views).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pcseg.errors import InputError
from pcseg.io import Scan
from pcseg.parts import LANDMARK_KEYS, LANDMARK_NAMES

from . import hud
from .camera import project
from .colouring import BACKGROUND_RGB, part_colours, value_colours
from .display import DisplayError
from .overlay import Overlay, to_world

__all__ = ["Pane", "Rendering", "ViewerWindow", "MODES", "KEY_HELP"]

log = logging.getLogger(__name__)

#: colour modes, in the order the keys list them.
MODES = ("parts", "hks", "file")
KEY_HELP = "P parts  H HKS  [ ] HKS scale  C file colours  L landmarks  Q quit"
N_HKS_TIMES = 8
#: where the window asks to be put on the screen (pixels from the top-left).
WINDOW_ORIGIN = (50, 50)
_MODE_NAMES = {"parts": "parts", "hks": "HKS", "file": "the file's own colours"}


@dataclass
class Pane:
    """One cloud in the window, with its landmarks.

    Attributes
    ----------
    scan : Scan
        As read; non-finite points are not drawn.
    title : str
        Shown above the cloud (compare mode) or in the legend.
    landmarks : dict of str to (3,) float
        Landmark key to position, in the scan's coordinates.
    """

    scan: Scan
    title: str
    landmarks: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.finite = np.all(np.isfinite(self.scan.points), axis=1)
        if not self.finite.any():
            raise InputError(f"{self.title}: has no finite points to show")
        self.points = self.scan.points[self.finite]
        self.center = 0.5 * (self.points.min(axis=0) + self.points.max(axis=0))
        self.offset = np.zeros(3)
        self.hks: np.ndarray | None = None

    @property
    def labels(self) -> np.ndarray | None:
        return None if self.scan.labels is None else self.scan.labels[self.finite]

    @property
    def body_points(self) -> np.ndarray:
        """(m, 3) float: the points that are body (label > 0) when the file says, else all.

        A floor (label 0) is wider than the person is tall; the view axes come
        from the body alone.
        """
        labels = self.labels
        if labels is not None and self.scan.label_kind != "clusters" and np.any(labels > 0):
            return self.points[labels > 0]
        return self.points

    @property
    def own_colors(self) -> np.ndarray | None:
        return None if self.scan.colors is None else self.scan.colors[self.finite]


@dataclass
class Rendering:
    """One rendered view and where things are in it.

    Attributes
    ----------
    image : (height, width, 3) uint8
        RGB pixels as the window shows them.
    overlay_rects : list of (4,) int
        ``(u0, v0, u1, v1)`` pixel boxes (inclusive) covered by the legend,
        help, messages, titles and landmark names.
    intrinsic : (3, 3) float
    extrinsic : (4, 4) float
        The camera.
    points : list of (n_i, 3) float
        Each pane's drawn points in world coordinates (compare mode moves
        the panes side by side).
    """

    image: np.ndarray
    overlay_rects: list
    intrinsic: np.ndarray
    extrinsic: np.ndarray
    points: list


def _vector(values: np.ndarray):
    import open3d as o3d

    return o3d.utility.Vector3dVector(np.ascontiguousarray(values, dtype=np.float64))


class ViewerWindow:
    """An Open3D window showing panes coloured by part, with legend and landmarks.

    Parameters
    ----------
    panes : list of Pane
        One cloud, or two to compare side by side.
    width, height : int
        Window size in pixels.
    visible : bool
        Show the window (False: draw for a screenshot only).
    point_size : float
        Point size in pixels.
    mode : {"parts", "hks", "file"}, optional
        Initial colouring; default parts, or the file's colours for an
        unlabelled coloured file.
    text_scale : int, optional
        Overlay font scale (1: 16 px lines); default 1, 2 from 1350 pixels high.
    title : str
        Window title.
    hks_index : int
        HKS scale shown in HKS mode, 0 (smallest time) .. 7.
    show_landmarks : bool
        Show the landmark markers and names at first.
    """

    #: say so in the window when a pane has no part labels to colour by.
    warn_unlabelled = True

    def __init__(
        self,
        panes: list[Pane],
        width: int = 1024,
        height: int = 768,
        visible: bool = True,
        point_size: float = 3.0,
        mode: str | None = None,
        text_scale: int | None = None,
        title: str = "pcseg view",
        hks_index: int = N_HKS_TIMES // 2 - 1,
        show_landmarks: bool = True,
    ) -> None:
        import open3d as o3d

        if mode is not None and mode not in MODES:
            raise ValueError(f"mode should be one of {MODES}, is {mode!r}")
        self.panes = panes
        self.text_scale = int(text_scale) if text_scale else max(1, round(height / 900))
        if not 0 <= hks_index < N_HKS_TIMES:
            raise ValueError(f"hks_index should be in 0..{N_HKS_TIMES - 1}, is {hks_index}")
        self.hks_index = int(hks_index)
        self.show_landmarks = True
        self.message = ""
        self.overlay_rects: list[tuple[int, int, int, int]] = []
        self.closed = False
        self.help_text = getattr(self, "help_text", KEY_HELP)
        self._last_camera: tuple | None = None
        self._ticked = False

        o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
        self.vis = o3d.visualization.VisualizerWithKeyCallback()
        if not self.vis.create_window(
            window_name=title,
            width=width,
            height=height,
            left=WINDOW_ORIGIN[0],
            top=WINDOW_ORIGIN[1],
            visible=visible,
        ):
            raise DisplayError(
                "cannot open an OpenGL window (no working display, and Open3D's EGL "
                "offscreen rendering failed: is Mesa's libegl-mesa0 installed?)"
            )
        opt = self.vis.get_render_option()
        opt.background_color = BACKGROUND_RGB / 255.0
        opt.light_on = False
        opt.point_size = float(point_size)
        opt.mesh_show_back_face = True
        opt.show_coordinate_frame = False

        self.scale = max(float(np.linalg.norm(np.ptp(p.points, axis=0))) for p in panes)
        self.up, self.front = _view_axes(np.concatenate([p.body_points for p in panes]))
        self.spacing = 1.1 * max(_horizontal_diameter(p.points, self.up) for p in panes)
        right = np.cross(self.up, self.front)
        self._place(right)
        if mode is None:
            labelled = all(p.labels is not None for p in panes)
            coloured = all(p.own_colors is not None for p in panes)
            mode = "file" if coloured and not labelled else "parts"
        self.clouds = []
        for pane in panes:
            cloud = o3d.geometry.PointCloud()
            cloud.points = _vector(pane.points + pane.offset)
            self.clouds.append(cloud)
        self.mode = "parts"
        self.set_mode(mode)
        for cloud in self.clouds:
            self.vis.add_geometry(cloud, reset_bounding_box=True)
        self.overlay = o3d.geometry.TriangleMesh()
        self._set_camera()
        self._refresh(force=True, first=True)
        self.vis.add_geometry(self.overlay, reset_bounding_box=False)
        self._register_keys()
        self.vis.register_animation_callback(self._on_tick)
        if not show_landmarks:
            self.set_landmarks_visible(False)

    # ----------------------------------------------------------------- geometry

    def _place(self, right: np.ndarray) -> None:
        """Put the panes side by side along ``right`` around the first pane's centre."""
        k = len(self.panes)
        base = self.panes[0].center
        for i, pane in enumerate(self.panes):
            pane.offset = base - pane.center + right * self.spacing * (i - (k - 1) / 2)

    def _set_camera(self) -> None:
        vc = self.vis.get_view_control()
        vc.set_front(self.front)
        vc.set_up(self.up)
        vc.set_lookat(np.mean([p.center + p.offset for p in self.panes], axis=0))
        vc.set_zoom(0.7 if len(self.panes) == 1 else 0.55)
        self.overlay_depth = 0.004 * self.scale
        vc.set_constant_z_near(0.5 * self.overlay_depth)
        # move the clouds right, out from under the legend, as far as the window allows
        intrinsic, extrinsic = self.camera()
        sample = np.concatenate(
            [p.points[:: max(1, len(p.points) // 4000)] + p.offset for p in self.panes]
        )
        uv, _ = project(sample, intrinsic, extrinsic)
        u = uv[np.isfinite(uv[:, 0]), 0]
        if len(u):
            width = 2 * intrinsic[0, 2] + 1
            shift = min(110.0 * self.text_scale, width - 10.0 - float(u.max()))
            if shift > 1.0:
                vc.translate(shift, 0.0)

    def camera(self) -> tuple[np.ndarray, np.ndarray]:
        """The current camera: ``(intrinsic (3, 3), extrinsic (4, 4))``."""
        params = self.vis.get_view_control().convert_to_pinhole_camera_parameters()
        return np.array(params.intrinsic.intrinsic_matrix), np.array(params.extrinsic)

    # ----------------------------------------------------------------- colours

    def _colour_clouds(self) -> None:
        for pane, cloud in zip(self.panes, self.clouds, strict=True):
            cloud.colors = _vector(self._pane_colours(pane) / 255.0)

    def _pane_colours(self, pane: Pane) -> np.ndarray:
        if self.mode == "file" and pane.own_colors is not None:
            return pane.own_colors
        if self.mode == "hks" and pane.hks is not None:
            return value_colours(pane.hks[:, self.hks_index])
        return part_colours(pane.labels, len(pane.points))

    def _hks(self, pane: Pane) -> np.ndarray | None:
        if pane.hks is not None:
            return pane.hks
        try:
            from pcseg.features import input_point_hks
        except ImportError:
            self.message = "HKS colouring is not available (pcseg.features.input_point_hks missing)"
            log.warning("%s", self.message)
            return None
        from pcseg.errors import PcsegError

        for other in self.panes:  # truth and result of one scan share their geometry
            if other.hks is not None and np.array_equal(other.points, pane.points):
                pane.hks = other.hks
                return pane.hks
        faces = pane.scan.faces if pane.finite.all() else None
        log.info("computing HKS of %s (%d points)", pane.title, len(pane.points))
        try:
            hks = np.asarray(input_point_hks(pane.points, faces=faces, n_times=N_HKS_TIMES))
        except PcsegError as exc:
            self.message = f"HKS failed: {exc}"
            log.warning("%s", self.message)
            return None
        if hks.shape != (len(pane.points), N_HKS_TIMES):
            self.message = (
                f"HKS has shape {hks.shape}, expected ({len(pane.points)}, {N_HKS_TIMES})"
            )
            return None
        pane.hks = hks
        return hks

    def set_mode(self, mode: str) -> None:
        """Colour by ``"parts"``, ``"hks"`` (at :attr:`hks_index`) or ``"file"`` colours.

        A mode that cannot be shown (HKS not importable or failing, a file
        without colours) leaves the colouring as it was and says why in the
        window.
        """
        if mode not in MODES:
            raise ValueError(f"mode should be one of {MODES}, is {mode!r}")
        self.message = ""
        fallback = self.mode if self.mode != mode else "parts"
        if mode == "hks" and not all(self._hks(p) is not None for p in self.panes):
            mode = fallback
        if mode == "file":
            plain = [p.title for p in self.panes if p.own_colors is None]
            if plain:
                self.message = f"{plain[0]} has no colours of its own"
                mode = fallback
        if mode == "parts":
            unlabelled = [p.title for p in self.panes if p.labels is None]
            if unlabelled and not self.message and self.warn_unlabelled:
                self.message = f"{unlabelled[0]} has no part labels"
        if hasattr(self, "overlay") and (mode != self.mode or mode == "hks"):
            log.info(
                "colouring: %s",
                _MODE_NAMES[mode]
                if mode != "hks"
                else f"HKS scale {self.hks_index + 1} of {N_HKS_TIMES}",
            )
        self.mode = mode
        self._colour_clouds()
        if hasattr(self, "overlay"):
            for cloud in self.clouds:
                self.vis.update_geometry(cloud)
            self._refresh(force=True)

    def step_hks(self, step: int) -> None:
        """Move the HKS scale by ``step`` (clamped to 0..7) and recolour."""
        self.hks_index = int(np.clip(self.hks_index + step, 0, N_HKS_TIMES - 1))
        self.set_mode("hks")

    def rebuild_markers(self) -> None:
        """Redraw the landmarks after the panes' landmarks changed."""
        self._refresh(force=True)

    def set_landmarks_visible(self, visible: bool) -> None:
        """Show or hide the landmark markers and names."""
        self.show_landmarks = bool(visible)
        log.info("landmarks %s", "shown" if visible else "hidden")
        self._refresh(force=True)

    # ----------------------------------------------------------------- overlay

    def compose(self, ov: Overlay, intrinsic: np.ndarray, extrinsic: np.ndarray) -> None:
        """Write the overlay for the current camera (subclasses add to it)."""
        width = int(round(2 * intrinsic[0, 2] + 1))
        height = int(round(2 * intrinsic[1, 2] + 1))
        s = self.text_scale
        rects = self.compose_legend(ov)
        help_text = _wrap(self.help_text, width - 20 - 2 * hud.PAD, s)
        help_v = height - 10 - 16 * s * (help_text.count("\n") + 1) - 2 * hud.PAD
        rects.insert(1, hud.text_box(ov, help_text, 10, help_v, s))
        if self.message:
            rects.append(hud.text_box(ov, self.message, 10, help_v - 16 * s - 2 * hud.PAD - 4, s))
        if len(self.panes) > 1:
            for pane in self.panes:
                uv, _ = project(
                    pane.points[:: max(1, len(pane.points) // 2000)] + pane.offset,
                    intrinsic,
                    extrinsic,
                )
                uv = uv[np.all(np.isfinite(uv), axis=1)]
                if len(uv):
                    u = float(np.median(uv[:, 0])) - len(pane.title) * 4.5 * s
                    v = float(uv[:, 1].min()) - 30 * s
                    rects.append(hud.text_box(ov, pane.title, int(u), int(max(v, 4)), s))
        if self.show_landmarks:
            for pane in self.panes:
                keys = [k for k in LANDMARK_KEYS if k in pane.landmarks]
                if not keys:
                    continue
                xyz = np.array([pane.landmarks[k] for k in keys]) + pane.offset
                uv, _ = project(xyz, intrinsic, extrinsic)
                shown = [
                    (k, u, v)
                    for k, (u, v) in zip(keys, uv, strict=True)
                    if np.isfinite(u) and np.isfinite(v)
                ]
                for _, u, v in shown:
                    rects.append(hud.marker(ov, u, v, s))
                for key, u, v in shown:
                    text = f"{key} {LANDMARK_NAMES[key]}"
                    du, dv = _free_spot(rects, u, v, text, s)
                    rects.append(hud.label(ov, text, u + du, v + dv, s))
        rects.extend(self.compose_extra(ov, intrinsic, extrinsic))
        self.overlay_rects = [
            (max(r[0], 0), max(r[1], 0), min(r[2], width - 1), min(r[3], height - 1)) for r in rects
        ]

    def compose_legend(self, ov: Overlay) -> list:
        """The panel at the top left (parts, HKS bar, ...); returns its rectangles."""
        s = self.text_scale
        if self.mode == "hks" and all(p.hks is not None for p in self.panes):
            title = f"HKS, scale {self.hks_index + 1} of {N_HKS_TIMES}"
            return [hud.colour_bar(ov, title, 10, 10, s)]
        if self.mode == "file":
            return [hud.text_box(ov, "the file's own colours", 10, 10, s)]
        if len(self.panes) == 1 and self.panes[0].scan.label_kind == "clusters":
            text = f"{self.panes[0].title}\ncolours are cluster ids, not parts"
            return [hud.text_box(ov, text, 10, 10, s)]
        title = "parts" if len(self.panes) > 1 else f"parts: {self.panes[0].title}"
        return [hud.legend(ov, title, hud.part_legend_entries(), 10, 10, s)]

    def compose_extra(self, ov: Overlay, intrinsic: np.ndarray, extrinsic: np.ndarray) -> list:
        """More overlay for subclasses; returns the rectangles it covers."""
        return []

    def _refresh(self, force: bool = False, first: bool = False) -> bool:
        """Re-place panes and rebuild the overlay if the camera moved."""
        import open3d as o3d

        intrinsic, extrinsic = self.camera()
        key = (intrinsic.tobytes(), extrinsic.tobytes())
        if not force and key == self._last_camera:
            return False
        self._last_camera = key
        if len(self.panes) > 1:
            self._place(extrinsic[0, :3])
            for pane, cloud in zip(self.panes, self.clouds, strict=True):
                cloud.points = _vector(pane.points + pane.offset)
                self.vis.update_geometry(cloud)
        ov = Overlay()
        self.compose(ov, intrinsic, extrinsic)
        px, tris, colors, layers = ov.arrays()
        self.overlay.vertices = _vector(
            to_world(px, layers, intrinsic, extrinsic, self.overlay_depth)
        )
        self.overlay.triangles = o3d.utility.Vector3iVector(tris.astype(np.int32))
        self.overlay.vertex_colors = _vector(colors)
        if not first:
            self.vis.update_geometry(self.overlay)
        return True

    # ----------------------------------------------------------------- events

    def _register_keys(self) -> None:
        def bind(char: str, action) -> None:
            def callback(_vis) -> bool:
                action()
                return False

            self.vis.register_key_callback(ord(char), callback)

        bind("P", lambda: self.set_mode("parts"))
        bind("H", lambda: self.set_mode("hks"))
        bind("C", lambda: self.set_mode("file"))
        bind("L", lambda: self.set_landmarks_visible(not self.show_landmarks))
        bind("[", lambda: self.step_hks(-1))
        bind("]", lambda: self.step_hks(+1))
        bind("Q", self.close)

    def press(self, char: str) -> None:
        """Do what pressing key ``char`` does (scripted sessions and tests)."""
        actions = {
            "P": lambda: self.set_mode("parts"),
            "H": lambda: self.set_mode("hks"),
            "C": lambda: self.set_mode("file"),
            "L": lambda: self.set_landmarks_visible(not self.show_landmarks),
            "[": lambda: self.step_hks(-1),
            "]": lambda: self.step_hks(+1),
            "Q": self.close,
        }
        actions[char.upper()]()

    def _on_tick(self, _vis) -> bool:
        if not self._ticked:  # the window is up and listening
            self._ticked = True
            self.on_open()
        if not self._refresh():
            time.sleep(0.01)
        return False

    def on_open(self) -> None:
        """Called once the window is on screen and takes input."""
        log.info("window open: %s", self.help_text)

    # ----------------------------------------------------------------- running

    def render(self) -> np.ndarray:
        """Draw the current view and return it.

        Returns
        -------
        image : (height, width, 3) uint8
            RGB, as shown in the window.
        """
        self._refresh()
        self.vis.poll_events()
        self.vis.update_renderer()
        buffer = np.asarray(self.vis.capture_screen_float_buffer(do_render=True))
        return np.round(np.clip(buffer, 0.0, 1.0) * 255).astype(np.uint8)

    def snapshot(self) -> Rendering:
        """Render the current view; the image with the camera and overlay layout."""
        image = self.render()
        intrinsic, extrinsic = self.camera()
        return Rendering(
            image,
            list(self.overlay_rects),
            intrinsic,
            extrinsic,
            [p.points + p.offset for p in self.panes],
        )

    def save_screenshot(self, path: str | Path) -> Path:
        """Render and write the view as a PNG (atomically)."""
        from matplotlib import pyplot as plt

        from pcseg.errors import WriteError
        from pcseg.io import atomic_path

        path = Path(path)
        image = self.render()
        try:
            with atomic_path(path) as tmp:
                plt.imsave(tmp, image, format="png")
        except OSError as exc:
            raise WriteError(f"{path}: cannot write ({exc.strerror or exc})") from None
        log.info("wrote %s (%dx%d)", path, image.shape[1], image.shape[0])
        return path

    def run(self) -> None:
        """Hand the window to the user until it is closed."""
        self.vis.run()
        self.closed = True

    def close(self) -> None:
        """Close the window (ends :meth:`run`)."""
        self.closed = True
        self.vis.close()

    def destroy(self) -> None:
        self.vis.destroy_window()


def _view_axes(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Up and front (the thinnest other axis) unit vectors.

    Up is the scan preparation's (which finds and sets aside a floor), or the
    longest-axis guess when the preparation refuses the cloud.
    """
    from pcseg.errors import PcsegError
    from pcseg.frame import guess_up_axis, robust_extent
    from pcseg.prepare import prepare_scan

    axes = {"x": 0, "y": 1, "z": 2}
    try:
        up_axis = prepare_scan(points).up_axis
    except PcsegError:
        up_axis = guess_up_axis(points)
    sign = -1.0 if up_axis.startswith("-") else 1.0
    up_i = axes[up_axis.lstrip("+-")]
    extent = robust_extent(points)
    others = [i for i in range(3) if i != up_i]
    front_i = min(others, key=lambda i: extent[i])
    up, front = np.zeros(3), np.zeros(3)
    up[up_i] = sign
    front[front_i] = 1.0
    return up, front


def _horizontal_diameter(points: np.ndarray, up: np.ndarray) -> float:
    """Twice the largest distance from the vertical axis through the bbox centre."""
    center = 0.5 * (points.min(axis=0) + points.max(axis=0))
    rel = points - center
    horizontal = rel - np.outer(rel @ up, up)
    return 2.0 * float(np.sqrt((horizontal**2).sum(axis=1).max()))


def _overlaps(a: tuple, b: tuple) -> bool:
    return not (a[2] < b[0] or b[2] < a[0] or a[3] < b[1] or b[3] < a[1])


def _free_spot(rects: list, u: float, v: float, text: str, scale: int) -> tuple[float, float]:
    """Shift ``(du, dv)`` that keeps a landmark name clear of what is already drawn."""
    from .overlay import FONT_HEIGHT, text_width

    height = FONT_HEIGHT * scale + 6
    width = text_width(text, scale) + 6
    for du in (0, 40 * scale, 80 * scale, 160 * scale):
        for step in (0, -1, 1, -2, 2, -3, 3):
            dv = step * height
            top = v + dv - FONT_HEIGHT * scale - 6
            box = (u + du + 6, top, u + du + 6 + width, top + height - 1)
            if not any(_overlaps(box, r) for r in rects):
                return du, dv
    return 0.0, 0.0


def _wrap(text: str, max_px: float, scale: int) -> str:
    """Break a key-help line (items two spaces apart) into lines of at most ``max_px``."""
    from .overlay import text_width

    lines: list[str] = []
    for item in text.split("  "):
        if lines and text_width(lines[-1] + "  " + item, scale) <= max_px:
            lines[-1] += "  " + item
        else:
            lines.append(item)
    return "\n".join(lines)
