"""viewer.scene: the real Open3D window, rendered under a private Xvfb.

Every test draws with the window users get (legacy OpenGL on Mesa); the
screenshots are checked pixel by pixel against the palette and the camera.
"""

import sys

import numpy as np
import pytest
from matplotlib import pyplot as plt
from scipy import ndimage

import data_synth
from pcseg.io import Scan, read, read_landmarks, write_scan
from pcseg.parts import BODY_PART_IDS, LANDMARK_KEYS, PALETTE
from viewer import Pane, ViewerWindow, render
from viewer.camera import project
from viewer.colouring import BACKGROUND_RGB, MARKER_RGB, TEXT_RGB, UNLABELLED_RGB, colormap

SIZE = (800, 600)

#: every test here draws in a real window: on the shared private display
pytestmark = pytest.mark.usefixtures("xdisplay")


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    case = data_synth.generate_case("t_pose", seed=2, floor=True, n_points=20000)
    folder = tmp_path_factory.mktemp("case")
    data_synth.write_case(case, folder / "case.ply")
    return case, folder


def _truth_pane(case, landmarks=True) -> Pane:
    _, folder = case
    marks = read_landmarks(folder / "case.landmarks.json") if landmarks else {}
    return Pane(read(folder / "case.truth.ply"), "case.truth.ply", marks)


def _free_mask(rendering) -> np.ndarray:
    """Pixels not under the overlay (legend, help, labels)."""
    h, w, _ = rendering.image.shape
    free = np.ones((h, w), dtype=bool)
    for u0, v0, u1, v1 in rendering.overlay_rects:
        free[v0 : v1 + 1, u0 : u1 + 1] = False
    return free


def _is(image: np.ndarray, rgb) -> np.ndarray:
    return np.all(image == np.asarray(rgb, dtype=np.uint8), axis=-1)


def _cloud_pixels(rendering, pane_index=None) -> tuple[np.ndarray, np.ndarray]:
    """Integer pixels of the projected points (inside the image), and the image shape."""
    h, w, _ = rendering.image.shape
    clouds = rendering.points if pane_index is None else [rendering.points[pane_index]]
    uv, _ = project(np.concatenate(clouds), rendering.intrinsic, rendering.extrinsic)
    uv = np.round(uv[np.all(np.isfinite(uv), axis=1)]).astype(int)
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    return uv[inside], (h, w)


def test_background_colour_is_not_in_the_palette():
    assert not any((PALETTE == BACKGROUND_RGB).all(axis=1))


def test_truth_screenshot_shows_every_part_colour_and_background_off_the_cloud(case, tmp_path):
    truth, _ = case
    png = tmp_path / "truth.png"
    shot = render([_truth_pane(case, landmarks=False)], screenshot=png, size=SIZE)
    image = shot.image
    assert image.shape == (SIZE[1], SIZE[0], 3)
    free = _free_mask(shot)
    # every true part (and the floor, label 0) appears in its exact palette colour
    for label in np.unique(truth.labels):
        count = (_is(image, PALETTE[label]) & free).sum()
        assert count >= 30, f"part {label}: only {count} pixels of {PALETTE[label].tolist()}"
    # where no point projects (with a margin for the point size), only background shows
    uv, (h, w) = _cloud_pixels(shot)
    hit = np.zeros((h, w), dtype=bool)
    hit[uv[:, 1], uv[:, 0]] = True
    near = ndimage.binary_dilation(hit, iterations=4)
    off_cloud = free & ~near
    assert off_cloud.mean() > 0.3
    assert _is(image, BACKGROUND_RGB)[off_cloud].all()
    # and where points project, the cloud covers the background
    assert (~_is(image, BACKGROUND_RGB)[uv[:, 1], uv[:, 0]]).mean() > 0.98
    # the legend holds the eleven swatches and white text
    u0, v0, u1, v1 = shot.overlay_rects[0]
    legend = image[v0 : v1 + 1, u0 : u1 + 1]
    for pid in BODY_PART_IDS:
        assert _is(legend, PALETTE[pid]).sum() >= 25
    assert _is(legend, TEXT_RGB).sum() > 200
    # the PNG on disk is the rendered image
    on_disk = np.round(plt.imread(png)[..., :3] * 255).astype(np.uint8)
    np.testing.assert_array_equal(on_disk, image)


def test_landmarks_are_marked_and_named_and_the_key_hides_them(case):
    pane = _truth_pane(case)
    window = ViewerWindow([pane], width=SIZE[0], height=SIZE[1], visible=False)
    try:
        shown = window.snapshot()
        window.press("L")
        hidden = window.snapshot()
    finally:
        window.destroy()
    xyz = np.array([pane.landmarks[k] for k in LANDMARK_KEYS])
    uv, _ = project(xyz, shown.intrinsic, shown.extrinsic)
    uv = np.round(uv).astype(int)
    assert _is(shown.image, MARKER_RGB)[uv[:, 1], uv[:, 0]].all()
    # legend + help + 13 markers + 13 names
    assert len(shown.overlay_rects) == 2 + 2 * 13
    for u0, v0, u1, v1 in shown.overlay_rects[2 + 13 :]:
        assert _is(shown.image[v0 : v1 + 1, u0 : u1 + 1], TEXT_RGB).sum() > 20
    assert len(hidden.overlay_rects) == 2
    assert not _is(hidden.image, MARKER_RGB)[uv[:, 1], uv[:, 0]].all()
    for u0, v0, u1, v1 in shown.overlay_rects[2 + 13 :]:
        assert not _is(hidden.image[v0 : v1 + 1, u0 : u1 + 1], TEXT_RGB).any()


def test_compare_puts_two_results_side_by_side_with_linked_views(case):
    truth, folder = case
    pane_a = _truth_pane(case, landmarks=False)
    clusters = Scan(points=truth.points, labels=(truth.labels * 5) % 12, label_kind="clusters")
    pane_b = Pane(clusters, "kmeans.ply")
    window = ViewerWindow([pane_a, pane_b], width=SIZE[0], height=SIZE[1], visible=False)
    try:
        before = window.snapshot()
        window.vis.get_view_control().rotate(520.0, 0.0)  # about 90 degrees around the up axis
        after = window.snapshot()
    finally:
        window.destroy()
    for shot in (before, after):
        centres = []
        for i in range(2):
            uv, _ = project(shot.points[i], shot.intrinsic, shot.extrinsic)
            centres.append(np.median(uv, axis=0))
        (ua, va), (ub, vb) = centres
        assert ub - ua > 0.25 * SIZE[0], "B is not to the right of A"
        assert abs(va - vb) < 0.02 * SIZE[1], "the two results are not level"
        free = _free_mask(shot)
        for pid in (1, 10):
            assert (_is(shot.image, PALETTE[pid]) & free).sum() >= 20
        assert len(shot.overlay_rects) == 2 + 2  # legend, help, two titles
    # both panes turned with the camera: each shows the same side of its cloud
    for shot in (before, after):
        d = [project(p, shot.intrinsic, shot.extrinsic)[1] for p in shot.points]
        nearest_a = set(np.argsort(d[0])[:500].tolist())
        nearest_b = set(np.argsort(d[1])[:500].tolist())
        assert len(nearest_a & nearest_b) > 250


def _small_pane(case, tmp_path, n=2500) -> Pane:
    truth, _ = case
    keep = np.sort(np.random.default_rng(0).choice(len(truth.points), n, replace=False))
    return Pane(Scan(points=truth.points[keep], labels=truth.labels[keep]), "small.ply")


def test_hks_key_colours_by_hks_and_the_scale_keys_change_it(case, tmp_path):
    pytest.importorskip("pcseg.features")
    truth = _small_pane(case, tmp_path)
    result = Pane(
        Scan(
            points=truth.scan.points, labels=truth.scan.labels[::-1].copy(), label_kind="clusters"
        ),
        "result.ply",
    )
    window = ViewerWindow([truth, result], width=SIZE[0], height=SIZE[1], visible=False)
    try:
        parts = window.snapshot()
        window.press("H")
        assert window.mode == "hks", window.message
        assert truth.hks is result.hks  # one scan, one HKS for both sides
        fine = window.snapshot()
        window.press("]")
        window.press("]")
        coarse = window.snapshot()
    finally:
        window.destroy()
    lut = colormap(np.linspace(0.0, 1.0, 256))
    for shot in (fine, coarse):
        uv, _ = _cloud_pixels(shot)
        free = _free_mask(shot)[uv[:, 1], uv[:, 0]]
        colours = shot.image[uv[:, 1], uv[:, 0]][free]
        body = ~_is(colours, BACKGROUND_RGB) & ~_is(colours, PALETTE[0])
        in_lut = (colours[body][:, None, :] == lut[None]).all(axis=2).any(axis=1)
        assert in_lut.mean() > 0.99
        # the legend became a colour bar: not the parts legend's size
        assert shot.overlay_rects[0] != parts.overlay_rects[0]
    changed = np.any(fine.image != coarse.image, axis=2) & _free_mask(fine)
    assert changed.sum() > 500


def test_hks_key_without_the_feature_module_shows_a_message(case, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pcseg.features", None)  # as if it were not installed
    window = ViewerWindow(
        [_small_pane(case, tmp_path, 500)], width=SIZE[0], height=SIZE[1], visible=False
    )
    try:
        before = window.snapshot()
        window.press("H")
        after = window.snapshot()
    finally:
        window.destroy()
    assert window.mode == "parts"
    assert "HKS" in window.message and "not available" in window.message
    assert len(after.overlay_rects) == len(before.overlay_rects) + 1  # the message box


def test_file_colours_mode_and_an_unlabelled_file(tmp_path):
    rng = np.random.default_rng(1)
    points = rng.normal(size=(3000, 3)) * [0.2, 0.1, 0.8]
    colours = np.tile(np.array([[12, 200, 99]], dtype=np.uint8), (3000, 1))
    write_scan(tmp_path / "coloured.ply", Scan(points=points, colors=colours))
    pane = Pane(read(tmp_path / "coloured.ply"), "coloured.ply")
    window = ViewerWindow([pane], width=SIZE[0], height=SIZE[1], visible=False)
    try:
        assert window.mode == "file"  # no labels, own colours: shown as they are
        own = window.snapshot()
        window.press("P")
        plain = window.snapshot()
    finally:
        window.destroy()
    assert (_is(own.image, [12, 200, 99]) & _free_mask(own)).sum() > 500
    assert not _is(plain.image, [12, 200, 99]).any()
    assert (_is(plain.image, UNLABELLED_RGB) & _free_mask(plain)).sum() > 500
    assert "no part labels" in window.message


def test_a_clustering_alone_is_not_shown_with_the_parts_legend(case):
    truth, _ = case
    clusters = Pane(Scan(points=truth.points, labels=truth.labels, label_kind="clusters"), "k.ply")
    shot = render([clusters], size=SIZE)
    parts = render([_truth_pane(case, landmarks=False)], size=SIZE)
    u0, v0, u1, v1 = shot.overlay_rects[0]
    assert v1 - v0 < (parts.overlay_rects[0][3] - parts.overlay_rects[0][1]) / 3
    legend = shot.image[v0 : v1 + 1, u0 : u1 + 1]
    assert not any(_is(legend, PALETTE[pid]).any() for pid in BODY_PART_IDS)


def test_non_finite_points_are_left_out(tmp_path):
    points = np.random.default_rng(2).normal(size=(500, 3))
    points[::7] = np.nan
    pane = Pane(Scan(points=points, labels=np.full(500, 10)), "nan.ply")
    assert len(pane.points) == 500 - len(range(0, 500, 7))
    shot = render([pane], size=(320, 240))
    assert (_is(shot.image, PALETTE[10]) & _free_mask(shot)).sum() > 100
