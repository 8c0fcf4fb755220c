"""data_synth.preview: front/side views and the PNG."""

from __future__ import annotations

import numpy as np
import pytest

from data_synth import generate_case
from data_synth.preview import draw_preview, view_coordinates
from pcseg.errors import WriteError


def test_front_view_shows_the_persons_left_on_the_viewers_right():
    up, forward = np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0])
    left = np.cross(up, forward)
    views = view_coordinates(np.array([left, -left, forward]), up, forward)
    front_xy, front_depth = views["front"]
    assert front_xy[0, 0] > front_xy[1, 0]
    assert front_depth[2] > 0  # the front is nearest the viewer in front
    side_xy, side_depth = views["side"]
    assert side_depth[0] > side_depth[1]  # the side view looks at the left side
    assert side_xy[2, 1] == pytest.approx(0.0)


def test_draw_preview(tmp_path):
    case = generate_case("a_pose", 2, n_points=6000, units="mm", up="y")
    out = draw_preview(case, tmp_path / "p.png")
    assert out.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(WriteError):
        draw_preview(case, tmp_path / "missing" / "p.png")
