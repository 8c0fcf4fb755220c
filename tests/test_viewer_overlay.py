"""viewer.overlay, viewer.hud and viewer.colouring: what is drawn where, in pixels."""

import numpy as np
import pytest
from matplotlib.path import Path as MplPath

from pcseg.parts import BODY_PART_IDS, PALETTE, PART_NAMES
from viewer import hud
from viewer.camera import project
from viewer.colouring import (
    BACKGROUND_RGB,
    MARKER_RGB,
    PANEL_RGB,
    TEXT_RGB,
    UNLABELLED_RGB,
    colormap,
    part_colours,
    value_colours,
)
from viewer.overlay import FONT_ADVANCE, FONT_HEIGHT, Overlay, text_template, to_world


def _covered(vertices: np.ndarray, triangles: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Pixels whose centre lies inside any triangle (a software rasteriser for checks)."""
    h, w = shape
    vv, uu = np.mgrid[0:h, 0:w]
    centres = np.c_[uu.ravel(), vv.ravel()].astype(float)
    mask = np.zeros(h * w, dtype=bool)
    for tri in triangles:
        mask |= MplPath(vertices[tri]).contains_points(centres)
    return mask.reshape(h, w)


def test_overlay_colours_are_not_palette_colours():
    palette = {tuple(c) for c in PALETTE.tolist()}
    for rgb in (BACKGROUND_RGB, TEXT_RGB, PANEL_RGB, MARKER_RGB):
        assert tuple(rgb.tolist()) not in palette


def test_rect_covers_exactly_its_pixels():
    ov = Overlay()
    ov.rect(3, 2, 7, 4, (10, 20, 30))
    vertices, triangles, colors, layers = ov.arrays()
    covered = _covered(vertices, triangles, (10, 12))
    expected = np.zeros((10, 12), dtype=bool)
    expected[2:5, 3:8] = True
    assert (covered == expected).all()
    np.testing.assert_allclose(colors, np.tile([10, 20, 30], (4, 1)) / 255)
    assert layers.tolist() == [0, 0, 0, 0]


def test_text_is_drawn_inside_its_reported_box():
    ov = Overlay()
    width, height = ov.text("left_upper_arm", 20, 30, scale=2, box=(0, 0, 0), pad=2)
    assert width == len("left_upper_arm") * FONT_ADVANCE * 2 and height == FONT_HEIGHT * 2
    vertices, triangles, _, layers = ov.arrays()
    glyphs = layers == layers.max()
    assert glyphs.sum() > 100
    u, v = vertices[glyphs, 0], vertices[glyphs, 1]
    assert u.min() >= 20 - 0.5 and u.max() <= 20 + width
    assert v.min() >= 30 - 0.5 and v.max() <= 30 + height
    # the box is one layer behind the glyphs and surrounds them with the padding
    box = vertices[~glyphs]
    assert box[:, 0].min() == 20 - 2 - 0.5 and box[:, 1].min() == 30 - 2 - 0.5


def test_text_template_differs_by_text_and_is_cached():
    a, _ = text_template("fp1 left_hand")
    b, _ = text_template("fp4 right_hand")
    assert a.shape != b.shape or not np.allclose(a, b)
    assert text_template("fp1 left_hand")[0] is a
    empty, tris = text_template("   ")
    assert empty.shape == (0, 2) and tris.shape == (0, 3)


def test_to_world_puts_vertices_on_their_pixels_and_layers_in_front():
    f = 400.0
    intrinsic = np.array([[f, 0, 319.5], [0, f, 239.5], [0, 0, 1]])
    extrinsic = np.eye(4)
    extrinsic[:3, 3] = [0.3, -0.2, 4.0]
    px = np.array([[10.0, 20.0], [600.0, 400.0], [320.0, 240.0]])
    world = to_world(px, np.array([0, 1, 2]), intrinsic, extrinsic, depth=0.05)
    uv, depth = project(world, intrinsic, extrinsic)
    np.testing.assert_allclose(uv, px, atol=1e-6)
    assert depth[0] > depth[1] > depth[2] > 0  # higher layer, nearer the camera


def test_legend_lists_the_eleven_parts_in_order_with_palette_swatches():
    entries = hud.part_legend_entries()
    assert [text.split()[1] for _, text in entries] == [PART_NAMES[i] for i in BODY_PART_IDS]
    ov = Overlay()
    rect = hud.legend(ov, "parts", entries, 10, 10)
    _, _, colors, _ = ov.arrays()
    drawn = {tuple(np.round(c * 255).astype(int)) for c in colors}
    for pid in BODY_PART_IDS:
        assert tuple(PALETTE[pid].tolist()) in drawn
    assert rect[0] == 10 and rect[1] == 10
    assert rect[3] - rect[1] >= 12 * FONT_HEIGHT  # title + 11 rows


def test_part_colours_and_value_colours():
    labels = np.array([0, 1, 11, 5])
    np.testing.assert_array_equal(part_colours(labels, 4), PALETTE[labels])
    assert (part_colours(None, 3) == UNLABELLED_RGB).all()
    values = np.array([np.nan, 0.0, 1.0, 2.0, np.nan])
    colours = value_colours(values)
    assert (colours[[0, 4]] == PALETTE[0]).all()  # no value: background grey
    lut = {tuple(c) for c in colormap(np.linspace(0, 1, 256)).tolist()}
    assert all(tuple(c) in lut for c in colours[1:4].tolist())
    assert len({tuple(c) for c in colours[1:4].tolist()}) == 3  # low, middle, high differ
    constant = value_colours(np.full(5, 3.0))
    assert len({tuple(c) for c in constant.tolist()}) == 1


@pytest.mark.parametrize("text", ["fp12 waist_line", "x"])
def test_label_sits_up_and_right_of_its_marker(text):
    ov = Overlay()
    u0, v0, u1, v1 = hud.label(ov, text, 200.0, 100.0)
    assert u0 > 200 and v1 < 100
    vertices, _, _, _ = ov.arrays()
    assert vertices[:, 0].min() >= u0 - 0.5 and vertices[:, 0].max() <= u1 + 0.5
    assert vertices[:, 1].min() >= v0 - 0.5 and vertices[:, 1].max() <= v1 + 0.5
