"""pcseg.cli.main: the console entry point, and every named bad input through it."""

from __future__ import annotations

import logging
import subprocess
import sys
from pathlib import Path

import numpy as np
import open3d as o3d
import pytest
from plyfile import PlyData, PlyElement

import pcseg
from pcseg import io
from pcseg.cli.main import OWN_LOGGERS, SUBCOMMANDS, _configure_logging, main
from pcseg.errors import ReadError


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"pcseg {pcseg.__version__}"


def test_no_command_prints_help_and_fails(capsys):
    assert main([]) == 2
    err = capsys.readouterr().err
    assert "usage: pcseg" in err and all(name in err for name in SUBCOMMANDS)


def test_unknown_command(capsys):
    with pytest.raises(SystemExit) as info:
        main(["sgement", "x.ply"])
    assert info.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


@pytest.mark.parametrize("command", sorted(SUBCOMMANDS))
def test_every_subcommand_has_help(command, capsys):
    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: pcseg {command}") and "--debug" in out


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_shows_the_error_instead(where, tmp_path):
    argv = ["info", str(tmp_path / "missing.ply")]
    argv.insert(0 if where == "before" else 1, "--debug")
    with pytest.raises(ReadError, match="no such file"):
        main(argv)


@pytest.mark.parametrize(
    "argv", [["-qq", "info", "F"], ["info", "-qq", "F"], ["--quiet", "-q", "info", "F"]]
)
def test_log_options_before_or_after_the_subcommand(argv, tmp_path, body_points, run_cli):
    """rasterio-style ``pcseg -q info F`` as well as ``pcseg info -q F``."""
    path = tmp_path / "few.ply"
    _with_nan(4)(path, body_points)
    code, _, err = run_cli(["info", path])
    assert code == 0 and "dropping 4 of 600" in err  # the warning shows by default
    code, out, err = run_cli([str(path) if a == "F" else a for a in argv])
    assert code == 0 and err == "" and "points        600" in out


def test_verbose_shows_the_toolkit_s_debug_lines_not_the_libraries():
    """``-v`` used to put matplotlib's font search, line by line, in the log."""
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    own = {name: logging.getLogger(name).level for name in OWN_LOGGERS}
    try:
        _configure_logging(verbose=1, quiet=0)
        assert logging.getLogger("pcseg.segmenter").isEnabledFor(logging.DEBUG)
        assert logging.getLogger("data_synth.case").isEnabledFor(logging.DEBUG)
        assert not logging.getLogger("matplotlib.font_manager").isEnabledFor(logging.INFO)
        _configure_logging(verbose=0, quiet=2)
        assert not logging.getLogger("pcseg.segmenter").isEnabledFor(logging.WARNING)
    finally:
        root.handlers[:] = handlers
        root.setLevel(level)
        for name, own_level in own.items():
            logging.getLogger(name).setLevel(own_level)


# --------------------------------------------------------------------------- named bad inputs


def _ply(path: Path, points: np.ndarray) -> None:
    table = np.empty(len(points), dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    table["x"], table["y"], table["z"] = np.asarray(points, dtype=np.float32).T
    PlyData([PlyElement.describe(table, "vertex")]).write(str(path))


def _truncated_ply(path, pts):
    _ply(path, pts)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) * 2 // 3])


def _xyz(path, pts, middle=None):
    lines = ["%.9g %.9g %.9g" % tuple(p) for p in pts]
    if middle is not None:
        lines.insert(len(lines) // 2, middle)
    path.write_text("\n".join(lines) + "\n")


def _with_nan(count):
    def make(path, pts):
        pts = pts.copy()
        pts[np.arange(count) * 7, 1] = np.nan
        _ply(path, pts)

    return make


#: case -> (file name, writer(path, body points), message fragment)
BAD_INPUTS = {
    "missing-file": ("absent.ply", None, "no such file"),
    "directory": ("folder.ply", lambda p, _: p.mkdir(), "is a directory"),
    "unknown-format": ("scan.las", lambda p, pts: _xyz(p, pts), "unknown format '.las'"),
    "truncated-binary-ply": ("t.ply", _truncated_ply, "early end-of-file"),
    "garbage-pcd": (
        "g.pcd",
        lambda p, _: p.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(300)),
        "not a PCD",
    ),
    "truncated-pcd": (
        "t.pcd",
        lambda p, pts: (
            o3d.io.write_point_cloud(
                str(p), o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts)), write_ascii=True
            ),
            p.write_text(p.read_text()[:-2000]),
        ),
        "truncated PCD",
    ),
    "xyz-text-line-in-middle": ("m.xyz", lambda p, pts: _xyz(p, pts, "scanner paused"), "line 301"),
    "ply-zero-vertices": ("z.ply", lambda p, pts: _ply(p, pts[:0]), "holds no points"),
    "empty-file": ("e.xyz", lambda p, _: p.touch(), "the file is empty"),
    "obj-without-vertices": (
        "n.obj",
        lambda p, _: p.write_text("# exported\ng body\n"),
        "holds no points",
    ),
    "too-many-nan": ("nan.ply", _with_nan(60), "60 of 600 points have NaN"),
    "all-points-identical": (
        "same.ply",
        lambda p, pts: _ply(p, np.tile(pts[0], (50, 1))),
        "identical",
    ),
    "a-single-point": ("one.xyz", lambda p, pts: _xyz(p, pts[:1]), "a single usable point"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_is_one_clear_line_and_exit_2(case, tmp_path, body_points, run_cli):
    name, make, fragment = BAD_INPUTS[case]
    path = tmp_path / name
    if make is not None:
        make(path, body_points)
    code, out, err = run_cli(["info", path])
    assert code == 2
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("pcseg info: error: ") and fragment in lines[0]
    assert str(path) in lines[0]
    assert "Traceback" not in err


def test_a_few_nan_points_are_dropped_with_a_warning(tmp_path, body_points, run_cli):
    path = tmp_path / "few.ply"
    _with_nan(4)(path, body_points)
    code, out, err = run_cli(["info", path])
    assert code == 0
    assert "(4 with NaN/inf)" in out
    assert err.splitlines() == [
        f"pcseg: WARNING: {path}: dropping 4 of 600 points with NaN or infinite coordinates"
    ]
    code, _, err = run_cli(["info", "-qq", path])  # -q silences warnings
    assert code == 0 and err == ""


def test_labelled_output_reads_back_through_the_cli(tmp_path, body_scan, body_labels, run_cli):
    path = io.write_labelled(tmp_path / "l.ply", body_scan, body_labels)
    code, out, err = run_cli(["info", path])
    assert code == 0 and err == ""
    assert "points        600" in out


def test_version_and_info_do_not_import_the_heavy_subcommands(tmp_path, body_points):
    """Only the chosen subcommand's module is imported (scikit-learn alone took ~2 s)."""
    path = tmp_path / "c.ply"
    _ply(path, body_points)
    code = (
        "import sys\n"
        "from pcseg.cli.main import main\n"
        "heavy = ('sklearn', 'open3d', 'scipy', 'robust_laplacian', 'matplotlib')\n"
        "loaded = lambda: ','.join(m for m in heavy if m in sys.modules)\n"
        "try:\n    main(['--version'])\nexcept SystemExit:\n    pass\n"
        "print('after version:', loaded())\n"
        f"assert main(['-qq', 'info', {str(path)!r}]) == 0\n"
        "print('after info:', loaded())\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    lines = dict(ln.split(":", 1) for ln in done.stdout.splitlines() if ln.startswith("after "))
    assert lines["after version"].strip() == ""
    assert "sklearn" not in lines["after info"] and "matplotlib" not in lines["after info"]
