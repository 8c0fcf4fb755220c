"""Flat text and boxes drawn in front of the 3D scene (legend, labels, prompts).

The legacy Open3D window has no 2D widgets, so everything written on screen
is geometry: Open3D's built-in pixel font (``TriangleMesh.create_text``, one
font unit per pixel at ``scale=1``) and rectangles, laid out here in window
pixels and turned into a triangle mesh just beyond the camera's near plane
each time the camera moves (:func:`to_world`). Unlit, the mesh shows its
colours exactly, as a screenshot test needs.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from .camera import unproject

__all__ = ["FONT_HEIGHT", "FONT_ADVANCE", "Overlay", "text_template", "text_width", "to_world"]

#: line height and character advance of Open3D's pixel font, in font units.
FONT_HEIGHT = 16
FONT_ADVANCE = 9


@functools.lru_cache(maxsize=512)
def text_template(text: str) -> tuple[np.ndarray, np.ndarray]:
    """Glyph triangles of ``text`` in font units, ``x`` right and ``y`` down.

    Returns
    -------
    vertices : (k, 2) float
        Origin at the top-left of the line box (16 units high per line).
    triangles : (m, 3) int
    """
    import open3d as o3d

    if not text.strip():
        return np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64)
    mesh = o3d.t.geometry.TriangleMesh.create_text(text, depth=0.0)
    vertices = mesh.vertex.positions.numpy()[:, :2].astype(np.float64)
    triangles = mesh.triangle.indices.numpy().astype(np.int64)
    # the font's y grows upwards with the first baseline at 4; flip to rows
    vertices = np.stack([vertices[:, 0], FONT_HEIGHT - vertices[:, 1]], axis=1)
    vertices.setflags(write=False)
    triangles.setflags(write=False)
    return vertices, triangles


def text_width(text: str, scale: int = 1) -> float:
    """Width in pixels of the longest line of ``text`` at ``scale``."""
    return max(len(line) for line in text.split("\n")) * FONT_ADVANCE * scale


@dataclass
class Overlay:
    """Rectangles and text in window pixels, collected then built as one mesh.

    ``layer`` orders items front to back: a higher layer is drawn in front.
    """

    vertices: list = field(default_factory=list)
    triangles: list = field(default_factory=list)
    colors: list = field(default_factory=list)
    layers: list = field(default_factory=list)
    _count: int = 0

    def _add(self, vertices: np.ndarray, triangles: np.ndarray, color, layer: int) -> None:
        color = np.asarray(color, dtype=np.float64)
        if color.max() > 1.0:
            color = color / 255.0
        self.vertices.append(vertices)
        self.triangles.append(triangles + self._count)
        self.colors.append(np.broadcast_to(color, (len(vertices), 3)))
        self.layers.append(np.full(len(vertices), layer))
        self._count += len(vertices)

    def rect(self, u0: float, v0: float, u1: float, v1: float, color, layer: int = 0) -> None:
        """A filled rectangle covering pixel columns ``u0..u1`` and rows ``v0..v1``."""
        a, b = u0 - 0.5, u1 + 0.5
        c, d = v0 - 0.5, v1 + 0.5
        vertices = np.array([[a, c], [b, c], [b, d], [a, d]], dtype=np.float64)
        self._add(vertices, np.array([[0, 1, 2], [0, 2, 3]]), color, layer)

    def text(
        self,
        text: str,
        u: float,
        v: float,
        color=(255, 255, 255),
        scale: int = 1,
        layer: int = 2,
        box: tuple | None = None,
        pad: int = 2,
    ) -> tuple[float, float]:
        """Write ``text`` with its top-left corner at pixel ``(u, v)``.

        Parameters
        ----------
        box : RGB, optional
            Fill a rectangle of this colour behind the text (one layer back).

        Returns
        -------
        size : (2,) float
            Width and height of the text in pixels.
        """
        u, v = round(u), round(v)
        lines = text.split("\n")
        width = text_width(text, scale)
        height = len(lines) * FONT_HEIGHT * scale
        if box is not None:
            self.rect(u - pad, v - pad, u + width + pad - 1, v + height + pad - 1, box, layer - 1)
        for row, line in enumerate(lines):
            glyphs, tris = text_template(line)
            if len(glyphs) == 0:
                continue
            placed = glyphs * scale + [u - 0.5, v - 0.5 + row * FONT_HEIGHT * scale]
            self._add(placed, tris, color, layer)
        return width, height

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Everything collected so far.

        Returns
        -------
        vertices : (k, 2) float
            Pixel coordinates.
        triangles : (m, 3) int
        colors : (k, 3) float
            RGB in [0, 1].
        layers : (k,) int
        """
        if not self.vertices:
            return (
                np.zeros((0, 2)),
                np.zeros((0, 3), dtype=np.int64),
                np.zeros((0, 3)),
                np.zeros(0, dtype=np.int64),
            )
        return (
            np.concatenate(self.vertices),
            np.concatenate(self.triangles).astype(np.int64),
            np.concatenate(self.colors),
            np.concatenate(self.layers),
        )


def to_world(
    vertices_px: np.ndarray,
    layers: np.ndarray,
    intrinsic: np.ndarray,
    extrinsic: np.ndarray,
    depth: float,
    layer_step: float = 1e-3,
) -> np.ndarray:
    """Place overlay vertices in the world so they cover their pixels.

    Parameters
    ----------
    vertices_px : (k, 2) float
        Pixel coordinates (column, row).
    layers : (k,) int
        Higher layers are put slightly nearer the camera.
    intrinsic : (3, 3) float
    extrinsic : (4, 4) float
    depth : float
        Camera depth of layer 0; must lie beyond the near plane and in front
        of the scene.
    layer_step : float
        Relative depth step between layers.

    Returns
    -------
    points : (k, 3) float
        World coordinates.
    """
    layers = np.asarray(layers, dtype=np.float64)
    z = depth * (1.0 - layer_step * layers)
    return unproject(vertices_px, z, intrinsic, extrinsic)
