"""What the overlay shows: legend, key help, messages, landmark names, titles.

Each function writes onto an :class:`~viewer.overlay.Overlay` in window
pixels and returns the rectangle it covers ``(u0, v0, u1, v1)`` (inclusive
pixel columns and rows), so tests know where the overlay is and where the
scene shows through.
"""

from __future__ import annotations

import numpy as np

from pcseg.parts import BODY_PART_IDS, PALETTE, PART_NAMES

from .colouring import MARKER_RGB, PANEL_RGB, TEXT_RGB, colormap
from .overlay import FONT_HEIGHT, Overlay, text_width

__all__ = ["part_legend_entries", "legend", "colour_bar", "text_box", "label", "marker"]

Rect = tuple[int, int, int, int]

PAD = 6


def part_legend_entries() -> list[tuple[np.ndarray, str]]:
    """The eleven body parts as ``(rgb, "id name")`` legend rows, in id order."""
    return [(PALETTE[pid], f"{pid:>2} {PART_NAMES[pid]}") for pid in BODY_PART_IDS]


def legend(
    ov: Overlay, title: str, entries: list[tuple[np.ndarray, str]], u: int, v: int, scale: int = 1
) -> Rect:
    """A panel with a title line and one colour swatch plus text per entry."""
    row = (FONT_HEIGHT + 2) * scale
    swatch = FONT_HEIGHT * scale - 4 * scale
    width = max(
        [text_width(title, scale)] + [swatch + 6 * scale + text_width(t, scale) for _, t in entries]
    )
    height = row * (1 + len(entries))
    rect = (u, v, int(u + width + 2 * PAD), int(v + height + 2 * PAD))
    ov.rect(*rect, PANEL_RGB, layer=0)
    ov.text(title, u + PAD, v + PAD, TEXT_RGB, scale, layer=2)
    for i, (rgb, text) in enumerate(entries):
        top = v + PAD + row * (i + 1)
        y0 = top + 2 * scale
        ov.rect(u + PAD, y0, u + PAD + swatch - 1, y0 + swatch - 1, rgb, layer=1)
        ov.text(text, u + PAD + swatch + 6 * scale, top, TEXT_RGB, scale, layer=2)
    return rect


def colour_bar(ov: Overlay, title: str, u: int, v: int, scale: int = 1, steps: int = 64) -> Rect:
    """A panel with a title and a viridis bar labelled low / high."""
    bar_w, bar_h = 160 * scale, 12 * scale
    width = max(text_width(title, scale), bar_w)
    height = FONT_HEIGHT * scale * 2 + bar_h + 4 * scale
    rect = (u, v, int(u + width + 2 * PAD), int(v + height + 2 * PAD))
    ov.rect(*rect, PANEL_RGB, layer=0)
    ov.text(title, u + PAD, v + PAD, TEXT_RGB, scale, layer=2)
    top = v + PAD + FONT_HEIGHT * scale + 2 * scale
    colors = colormap(np.linspace(0.0, 1.0, steps))
    edges = np.linspace(0, bar_w, steps + 1).round().astype(int)
    for i in range(steps):
        ov.rect(u + PAD + edges[i], top, u + PAD + edges[i + 1] - 1, top + bar_h - 1, colors[i], 1)
    ov.text("low", u + PAD, top + bar_h + 2 * scale, TEXT_RGB, scale, layer=2)
    ov.text(
        "high",
        u + PAD + bar_w - text_width("high", scale),
        top + bar_h + 2 * scale,
        TEXT_RGB,
        scale,
        layer=2,
    )
    return rect


def text_box(ov: Overlay, text: str, u: int, v: int, scale: int = 1) -> Rect:
    """Text on a dark panel with its top-left corner at ``(u, v)``."""
    width, height = ov.text(text, u + PAD, v + PAD, TEXT_RGB, scale, layer=2)
    rect = (u, v, int(u + width + 2 * PAD - 1), int(v + height + 2 * PAD - 1))
    ov.rect(*rect, PANEL_RGB, layer=1)
    return rect


def label(ov: Overlay, text: str, u: float, v: float, scale: int = 1) -> Rect:
    """A landmark name beside the marker projected at pixel ``(u, v)``."""
    width, height = ov.text(
        text, u + 8, v - FONT_HEIGHT * scale - 4, TEXT_RGB, scale, layer=2, box=PANEL_RGB, pad=2
    )
    u0, v0 = round(u + 8) - 2, round(v - FONT_HEIGHT * scale - 4) - 2
    return (u0, v0, int(u0 + width + 3), int(v0 + height + 3))


def marker(ov: Overlay, u: float, v: float, scale: int = 1) -> Rect:
    """A landmark marker: a light square in a dark frame centred on pixel ``(u, v)``.

    Drawn in the overlay, so a landmark inside a limb (elbow, knee: joint
    centres) or behind the body stays visible.
    """
    u, v = int(round(u)), int(round(v))
    outer, inner = 4 * scale, 2 * scale
    ov.rect(u - outer, v - outer, u + outer, v + outer, PANEL_RGB, layer=3)
    ov.rect(u - inner, v - inner, u + inner, v + inner, MARKER_RGB, layer=4)
    return (u - outer, v - outer, u + outer, v + outer)
