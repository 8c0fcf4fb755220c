"""pcseg.io: every input format read back as written, labelled PLY, atomic writes, landmarks."""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path

import numpy as np
import open3d as o3d
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from plyfile import PlyData, PlyElement

from pcseg import io
from pcseg.errors import InputError, ReadError, WriteError
from pcseg.parts import LANDMARK_KEYS, LANDMARK_NAMES, PALETTE

# --------------------------------------------------------------------------- helpers


def write_ply_by_hand(
    path: Path,
    points: np.ndarray,
    coord_dtype: str = "f4",
    fields: dict[str, tuple[str, np.ndarray]] | None = None,
    faces: list | None = None,
    text: bool = False,
) -> None:
    """Write a PLY with plyfile: x y z of ``coord_dtype``, plus ``fields`` {name: (dtype, values)}.

    ``faces`` is a list of index sequences (any lengths: triangles, quads, ...).
    """
    fields = fields or {}
    dtype = [(a, coord_dtype) for a in "xyz"] + [(k, t) for k, (t, _) in fields.items()]
    table = np.empty(len(points), dtype=dtype)
    for i, a in enumerate("xyz"):
        table[a] = points[:, i]
    for k, (_, values) in fields.items():
        table[k] = values
    elements = [PlyElement.describe(table, "vertex")]
    if faces is not None:
        face_table = np.empty(len(faces), dtype=[("vertex_indices", object)])
        face_table["vertex_indices"] = [np.asarray(f, dtype=np.int32) for f in faces]
        elements.append(
            PlyElement.describe(
                face_table,
                "face",
                len_types={"vertex_indices": "u1"},
                val_types={"vertex_indices": "i4"},
            )
        )
    PlyData(elements, text=text).write(str(path))


def o3d_cloud(points: np.ndarray) -> o3d.geometry.PointCloud:
    return o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))


def o3d_mesh(vertices: np.ndarray, faces: np.ndarray) -> o3d.geometry.TriangleMesh:
    return o3d.geometry.TriangleMesh(
        o3d.utility.Vector3dVector(vertices), o3d.utility.Vector3iVector(faces.astype(np.int32))
    )


def leftovers(folder: Path, keep: set[str]) -> list[str]:
    """Names in ``folder`` other than ``keep`` (temporary files an atomic write left behind)."""
    return sorted(p.name for p in folder.iterdir() if p.name not in keep)


# --------------------------------------------------------------------------- round trips: clouds


def _ply_hand(path, pts, text, dtype):
    write_ply_by_hand(path, pts, coord_dtype=dtype, text=text)
    return pts.astype(dtype).astype(np.float64), 0.0


def _o3d_cloud_writer(ascii_, compressed=False):
    def write(path, pts):
        assert o3d.io.write_point_cloud(
            str(path), o3d_cloud(pts), write_ascii=ascii_, compressed=compressed
        )
        # Open3D writes float32 (binary) or as few as 6 significant digits (ASCII PLY, OFF)
        return pts, 1e-5 if ascii_ else 1e-6

    return write


def _text_by_hand(fmt, delimiter=" ", header=None):
    def write(path, pts):
        lines = [] if header is None else [header]
        lines += [delimiter.join(fmt % v for v in row) for row in pts]
        path.write_text("\n".join(lines) + "\n")
        return pts, 1e-9

    return write


CLOUD_CASES = {
    "ply-binary-f4": (".ply", lambda p, x: _ply_hand(p, x, False, "f4")),
    "ply-binary-f8": (".ply", lambda p, x: _ply_hand(p, x, False, "f8")),
    "ply-ascii-f4": (".ply", lambda p, x: _ply_hand(p, x, True, "f4")),
    "ply-ascii-f8": (".ply", lambda p, x: _ply_hand(p, x, True, "f8")),
    "ply-open3d-binary": (".ply", _o3d_cloud_writer(False)),
    "ply-open3d-ascii": (".ply", _o3d_cloud_writer(True)),
    "pcd-binary": (".pcd", _o3d_cloud_writer(False)),
    "pcd-ascii": (".pcd", _o3d_cloud_writer(True)),
    "pcd-binary-compressed": (".pcd", _o3d_cloud_writer(False, compressed=True)),
    "xyz-open3d": (".xyz", _o3d_cloud_writer(True)),
    "pts-open3d": (".pts", _o3d_cloud_writer(True)),
    "xyz-by-hand": (".xyz", _text_by_hand("%.17g")),
    "txt-commas-header": (".txt", _text_by_hand("%.17g", ",", header="x,y,z")),
    "txt-tabs": (".txt", _text_by_hand("%.17g", "\t")),
    "xyz-comma-in-comment": (".xyz", _text_by_hand("%.17g", header="# scanned 2026-12-13, 10:00")),
    "upper-case-suffix": (".PLY", lambda p, x: _ply_hand(p, x, False, "f8")),
    "pts-count-line": (".pts", lambda p, x: _text_by_hand("%.17g", header=str(len(x)))(p, x)),
}


@pytest.mark.parametrize("case", sorted(CLOUD_CASES))
def test_cloud_round_trip(case, tmp_path, body_points):
    suffix, writer = CLOUD_CASES[case]
    path = tmp_path / f"cloud{suffix}"
    expected, atol = writer(path, body_points)
    scan = io.read(path)
    assert scan.points.dtype == np.float64 and scan.points.shape == body_points.shape
    np.testing.assert_allclose(scan.points, expected, rtol=0, atol=atol)  # same points, same order
    assert scan.faces is None and not scan.is_mesh
    assert scan.path == path


@settings(max_examples=20, deadline=None)
@given(
    points=hnp.arrays(
        np.float64,
        st.tuples(st.integers(1, 30), st.just(3)),
        elements=st.floats(-1e7, 1e7, allow_nan=False, allow_infinity=False),
    ),
    suffix=st.sampled_from([".xyz", ".pts", ".txt"]),
    delimiter=st.sampled_from([" ", ",", "\t", ", "]),
)
def test_text_cloud_round_trip_property(points, suffix, delimiter, tmp_path_factory):
    path = tmp_path_factory.mktemp("txt") / f"c{suffix}"
    _text_by_hand("%.17g", delimiter)(path, points)
    np.testing.assert_array_equal(io.read(path).points, points)


def test_obj_vertex_only_cloud(tmp_path, body_points):
    path = tmp_path / "cloud.obj"
    path.write_text(
        "# a point cloud\n" + "".join("v %.17g %.17g %.17g\n" % tuple(p) for p in body_points)
    )
    scan = io.read(path)
    np.testing.assert_array_equal(scan.points, body_points)
    assert scan.faces is None


def test_obj_with_tabs_and_indented_lines(tmp_path, sphere_mesh):
    vertices, faces = sphere_mesh
    lines = ["v\t%.17g\t%.17g\t%.17g" % tuple(v) for v in vertices]
    lines += ["  f %d %d %d" % tuple(f + 1) for f in faces]
    (tmp_path / "tabs.obj").write_text("\n".join(lines) + "\n")
    scan = io.read(tmp_path / "tabs.obj")
    np.testing.assert_array_equal(scan.points, vertices)
    np.testing.assert_array_equal(scan.faces, faces)


@pytest.mark.parametrize(
    "name, text, n",
    [
        ("bom.xyz", "1 2 3\n4 5 6\n", 2),
        ("bom.obj", "v 1 2 3\nv 4 5 6\nv 7 8 9\nf 1 2 3\n", 3),
        ("bom.off", "OFF\n3 1 0\n1 2 3\n4 5 6\n7 8 9\n3 0 1 2\n", 3),
    ],
)
def test_a_byte_order_mark_is_not_data(name, text, n, tmp_path):
    """Windows tools start text files with a BOM; the first point must not be lost to it."""
    (tmp_path / name).write_text(text, encoding="utf-8-sig")
    scan = io.read(tmp_path / name)
    assert scan.n_points == n
    np.testing.assert_array_equal(scan.points[0], [1, 2, 3])
    if name != "bom.xyz":
        np.testing.assert_array_equal(scan.faces, [[0, 1, 2]])


def test_text_colours_are_read(tmp_path, body_points, rng):
    colors = rng.integers(0, 256, size=(len(body_points), 3))
    path = tmp_path / "coloured.xyz"
    path.write_text(
        "".join(
            "%.17g %.17g %.17g %d %d %d\n" % (*p, *c)
            for p, c in zip(body_points, colors, strict=True)
        )
    )
    scan = io.read(path)
    np.testing.assert_array_equal(scan.points, body_points)
    np.testing.assert_array_equal(scan.colors, colors)


# --------------------------------------------------------------------------- round trips: meshes


def _o3d_mesh_writer(ascii_):
    def write(path, v, f):
        assert o3d.io.write_triangle_mesh(str(path), o3d_mesh(v, f), write_ascii=ascii_)
        return v, 1e-5 if ascii_ else 1e-6

    return write


MESH_CASES = {
    "ply-binary": (".ply", _o3d_mesh_writer(False)),
    "ply-ascii": (".ply", _o3d_mesh_writer(True)),
    "obj-open3d": (".obj", _o3d_mesh_writer(True)),
    "off-open3d": (".off", _o3d_mesh_writer(True)),
    "ply-plyfile-f8": (
        ".ply",
        lambda p, v, f: (write_ply_by_hand(p, v, "f8", faces=list(f)), (v, 0.0))[1],
    ),
}


@pytest.mark.parametrize("case", sorted(MESH_CASES))
def test_mesh_round_trip(case, tmp_path, sphere_mesh):
    vertices, faces = sphere_mesh
    suffix, writer = MESH_CASES[case]
    path = tmp_path / f"mesh{suffix}"
    expected, atol = writer(path, vertices, faces)
    scan = io.read(path)
    assert scan.is_mesh
    np.testing.assert_allclose(scan.points, expected, rtol=0, atol=atol)
    np.testing.assert_array_equal(scan.faces, faces)
    assert scan.faces.dtype == np.int64


@pytest.mark.parametrize("ascii_", [False, True], ids=["binary", "ascii"])
def test_stl_round_trip_same_geometry(ascii_, tmp_path, sphere_mesh):
    """STL stores each triangle's corners separately; reading merges them back.

    The sphere's vertices come back in order of first appearance in the
    triangles, and the mesh is closed again (every edge in two triangles).
    """
    vertices, faces = sphere_mesh
    mesh = o3d_mesh(vertices, faces)
    mesh.compute_triangle_normals()
    path = tmp_path / "mesh.stl"
    if ascii_:  # Open3D cannot write ASCII STL
        _ascii_stl(path, vertices, faces)
    else:
        assert o3d.io.write_triangle_mesh(str(path), mesh)
        data = path.read_bytes()  # a binary header may start with 'solid': still binary
        path.write_bytes(b"solid by some exporter".ljust(80, b" ") + data[80:])
    scan = io.read(path)
    assert scan.faces.shape == faces.shape
    np.testing.assert_allclose(scan.points[scan.faces], vertices[faces], atol=1e-6)
    # shared corners are merged back: one vertex per sphere vertex, every triangle connected
    assert scan.n_points == len(vertices)
    order = np.unique(faces.ravel(), return_index=True)[1]  # first appearance in the faces
    np.testing.assert_allclose(scan.points, vertices[faces.ravel()[np.sort(order)]], atol=1e-6)
    edges = np.sort(scan.faces[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
    assert set(np.unique(edges, axis=0, return_counts=True)[1]) == {2}


QUAD_MESH_VERTICES = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0], [3, 0.5, 0], [1.5, 2, 0]],
    dtype=np.float64,
)
#: a quad, a triangle, a pentagon
QUAD_MESH_POLYGONS = [[0, 1, 2, 3], [1, 4, 5], [4, 6, 5, 7, 2]]
#: their fan triangulation from each polygon's first vertex
QUAD_MESH_TRIANGLES = np.array(
    [[0, 1, 2], [0, 2, 3], [1, 4, 5], [4, 6, 5], [4, 5, 7], [4, 7, 2]], dtype=np.int64
)


def _write_polygons(path: Path, fmt: str) -> None:
    v, polys = QUAD_MESH_VERTICES, QUAD_MESH_POLYGONS
    if fmt == "ply":
        write_ply_by_hand(path, v, "f8", faces=polys, text=True)
    elif fmt == "obj":  # 1-based, with texture/normal slots, one face by negative indices
        lines = [f"v {x} {y} {z}" for x, y, z in v]
        lines += ["f " + " ".join(f"{i + 1}/{i + 1}/1" for i in polys[0])]
        lines += ["f " + " ".join(str(i - len(v)) for i in polys[1])]
        lines += ["f " + " ".join(str(i + 1) for i in polys[2])]
        path.write_text("\n".join(lines) + "\n")
    else:  # off, with a comment and the counts on their own line
        lines = ["OFF", "# polygons", f"{len(v)} {len(polys)} 0"]
        lines += [f"{x} {y} {z}" for x, y, z in v]
        lines += [f"{len(p)} " + " ".join(map(str, p)) for p in polys]
        path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("fmt", ["ply", "obj", "off"])
def test_polygons_are_fan_triangulated(fmt, tmp_path):
    path = tmp_path / f"polygons.{fmt}"
    _write_polygons(path, fmt)
    scan = io.read(path)
    np.testing.assert_array_equal(scan.points, QUAD_MESH_VERTICES)
    np.testing.assert_array_equal(scan.faces, QUAD_MESH_TRIANGLES)


def test_off_with_counts_on_the_keyword_line(tmp_path):
    text = "OFF 4 2 0 # counts here\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3 255 0 0\n"
    (tmp_path / "one.off").write_text(text)
    scan = io.read(tmp_path / "one.off")
    np.testing.assert_array_equal(scan.points, QUAD_MESH_VERTICES[:4])
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2], [0, 2, 3]])


def test_big_endian_binary_ply(tmp_path, body_points, body_labels):
    table = np.empty(
        len(body_points), dtype=[("x", ">f8"), ("y", ">f8"), ("z", ">f8"), ("label", ">u2")]
    )
    table["x"], table["y"], table["z"] = body_points.T
    table["label"] = body_labels
    PlyData([PlyElement.describe(table, "vertex")], byte_order=">").write(str(tmp_path / "be.ply"))
    assert b"binary_big_endian" in (tmp_path / "be.ply").read_bytes()[:100]
    scan = io.read(tmp_path / "be.ply")
    np.testing.assert_array_equal(scan.points, body_points)
    np.testing.assert_array_equal(scan.labels, body_labels)


@pytest.mark.parametrize("fmt", ["ply", "off"])
def test_all_quad_mesh(fmt, tmp_path):
    quads = [[0, 1, 2, 3], [1, 4, 5, 2]]
    path = tmp_path / f"q.{fmt}"
    if fmt == "ply":
        write_ply_by_hand(path, QUAD_MESH_VERTICES[:6], faces=quads)
    else:  # with per-face colours, as some exporters write
        rows = ["%g %g %g" % tuple(v) for v in QUAD_MESH_VERTICES[:6]]
        rows += ["4 %d %d %d %d 0.5 0.5 0.5" % tuple(q) for q in quads]
        path.write_text("OFF\n6 2 0\n" + "\n".join(rows) + "\n")
    expected = [[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]]
    np.testing.assert_array_equal(io.read(path).faces, expected)


def test_off_colours_and_normals(tmp_path, sphere_mesh, rng):
    vertices, faces = sphere_mesh
    colors = rng.integers(0, 256, size=(len(vertices), 3))
    mesh = o3d_mesh(vertices, faces)
    mesh.vertex_colors = o3d.utility.Vector3dVector(colors / 255.0)
    mesh.compute_vertex_normals()
    path = tmp_path / "coloured.off"
    assert o3d.io.write_triangle_mesh(str(path), mesh)
    scan = io.read(path)
    np.testing.assert_array_equal(scan.colors, colors)
    np.testing.assert_allclose(scan.normals, np.asarray(mesh.vertex_normals), atol=1e-5)
    np.testing.assert_array_equal(scan.faces, faces)


# --------------------------------------------------------------------------- PLY properties


INT_TYPES = ["i1", "u1", "i2", "u2", "i4", "u4"]


@pytest.mark.parametrize("text", [False, True], ids=["binary", "ascii"])
@pytest.mark.parametrize("label_type", INT_TYPES)
def test_label_of_every_integer_type(label_type, text, tmp_path, body_points, body_labels):
    info = np.iinfo(np.dtype(label_type))
    labels = body_labels.copy()
    labels[0], labels[1] = info.min, info.max  # the type's extremes survive too
    path = tmp_path / "labelled.ply"
    write_ply_by_hand(path, body_points, fields={"label": (label_type, labels)}, text=text)
    scan = io.read(path)
    assert scan.labels.dtype == np.int64
    np.testing.assert_array_equal(scan.labels, labels)


def test_float_label_with_integer_values_is_accepted(tmp_path, body_points, body_labels):
    path = tmp_path / "f.ply"
    write_ply_by_hand(path, body_points, fields={"label": ("f4", body_labels.astype(np.float32))})
    np.testing.assert_array_equal(io.read(path).labels, body_labels)


@pytest.mark.parametrize("bad", [0.5, np.nan])
def test_float_label_with_fractions_is_refused(bad, tmp_path, body_points, body_labels):
    labels = body_labels.astype(np.float32)
    labels[7] = bad
    path = tmp_path / "f.ply"
    write_ply_by_hand(path, body_points, fields={"label": ("f4", labels)})
    with pytest.raises(ReadError, match="non-integer"):
        io.read(path)


@pytest.mark.parametrize(
    "names",
    [("red", "green", "blue"), ("r", "g", "b"), ("diffuse_red", "diffuse_green", "diffuse_blue")],
)
def test_uchar_colours(names, tmp_path, body_points, rng):
    colors = rng.integers(0, 256, size=(len(body_points), 3)).astype(np.uint8)
    fields = {n: ("u1", colors[:, i]) for i, n in enumerate(names)}
    write_ply_by_hand(tmp_path / "c.ply", body_points, fields=fields)
    scan = io.read(tmp_path / "c.ply")
    assert scan.colors.dtype == np.uint8
    np.testing.assert_array_equal(scan.colors, colors)


def test_ushort_colours_are_rescaled_not_wrapped(tmp_path, body_points, rng):
    colors8 = rng.integers(0, 256, size=(len(body_points), 3))
    colors8[0] = (255, 0, 128)
    colors16 = colors8 * 257  # 255 -> 65535, as 16-bit writers scale
    fields = {n: ("u2", colors16[:, i]) for i, n in enumerate(("red", "green", "blue"))}
    write_ply_by_hand(tmp_path / "c16.ply", body_points, fields=fields)
    np.testing.assert_array_equal(io.read(tmp_path / "c16.ply").colors, colors8)


@pytest.mark.parametrize("float_type", ["f4", "f8"])
def test_float_colours_become_uchar(float_type, tmp_path, body_points, rng):
    colors = rng.integers(0, 256, size=(len(body_points), 3))
    colors[0] = (255, 0, 255)
    fields = {n: (float_type, colors[:, i] / 255.0) for i, n in enumerate(("red", "green", "blue"))}
    write_ply_by_hand(tmp_path / "c.ply", body_points, fields=fields)
    np.testing.assert_array_equal(io.read(tmp_path / "c.ply").colors, colors)


def test_normals_are_read(tmp_path, body_points, rng):
    normals = rng.normal(size=body_points.shape)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    fields = {n: ("f8", normals[:, i]) for i, n in enumerate(("nx", "ny", "nz"))}
    write_ply_by_hand(tmp_path / "n.ply", body_points, fields=fields)
    np.testing.assert_array_equal(io.read(tmp_path / "n.ply").normals, normals)


def test_pcd_colours_and_normals(tmp_path, body_points, rng):
    colors = rng.integers(0, 256, size=body_points.shape)
    cloud = o3d_cloud(body_points)
    cloud.colors = o3d.utility.Vector3dVector(colors / 255.0)
    cloud.estimate_normals()
    assert o3d.io.write_point_cloud(str(tmp_path / "c.pcd"), cloud)
    scan = io.read(tmp_path / "c.pcd")
    np.testing.assert_array_equal(scan.colors, colors)
    np.testing.assert_allclose(scan.normals, np.asarray(cloud.normals), atol=1e-6)


# --------------------------------------------------------------------------- labelled output


@pytest.mark.parametrize("text", [False, True], ids=["binary", "ascii"])
@pytest.mark.parametrize("kind", ["parts", "clusters"])
def test_write_labelled_round_trip(kind, text, tmp_path, body_scan, body_labels):
    path = io.write_labelled(
        tmp_path / "out.ply",
        body_scan,
        body_labels,
        label_kind=kind,
        comments=["made by a test"],
        text=text,
    )
    back = io.read(path)
    np.testing.assert_array_equal(back.points, body_scan.points)  # float64, exact, same order
    np.testing.assert_array_equal(back.labels, body_labels)
    np.testing.assert_array_equal(back.colors, PALETTE[body_labels])
    assert back.label_kind == kind
    assert "made by a test" in back.comments
    assert back.faces is None


@pytest.mark.parametrize("text", [False, True], ids=["binary", "ascii"])
def test_write_labelled_keeps_nonfinite_points(text, tmp_path, body_points, body_labels):
    """One label per input point, always: NaN/inf points are written as they came."""
    points = body_points.copy()
    points[[4, 8, 15], [0, 1, 2]] = [np.nan, np.inf, -np.inf]
    path = io.write_labelled(tmp_path / "n.ply", io.Scan(points=points), body_labels, text=text)
    back = io.read(path)
    np.testing.assert_array_equal(back.points, points)  # NaN compares equal here
    np.testing.assert_array_equal(back.labels, body_labels)


@pytest.mark.parametrize("ascii_", [False, True], ids=["binary", "ascii"])
def test_pcd_keeps_nan_rows_in_place(ascii_, tmp_path, body_points):
    points = body_points.copy()
    points[[10, 11, 300]] = np.nan  # an organised scan's invalid returns
    assert o3d.io.write_point_cloud(str(tmp_path / "n.pcd"), o3d_cloud(points), write_ascii=ascii_)
    back = io.read(tmp_path / "n.pcd")
    assert back.n_points == len(points)
    np.testing.assert_array_equal(
        np.flatnonzero(~np.isfinite(back.points).all(axis=1)), [10, 11, 300]
    )


def test_write_labelled_layout_is_the_spec(tmp_path, mesh_scan):
    """SPEC.md: an integer vertex property ``label`` and ``red``/``green``/``blue`` colours."""
    labels = np.arange(mesh_scan.n_points) % 12
    ply = PlyData.read(str(io.write_labelled(tmp_path / "m.ply", mesh_scan, labels)))
    vertex = ply["vertex"]
    types = {prop.name: prop.val_dtype for prop in vertex.properties}
    assert np.issubdtype(np.dtype(types["label"]), np.integer)
    assert all(np.dtype(types[c]) == np.uint8 for c in ("red", "green", "blue"))
    assert list(types)[:3] == ["x", "y", "z"]
    assert len(ply["face"].data) == len(mesh_scan.faces)
    assert "pcseg label_kind parts" in ply.comments


def test_write_labelled_keeps_mesh_faces(tmp_path, mesh_scan):
    labels = np.arange(mesh_scan.n_points) % 12
    back = io.read(io.write_labelled(tmp_path / "m.ply", mesh_scan, labels))
    np.testing.assert_array_equal(back.points, mesh_scan.points)
    np.testing.assert_array_equal(back.faces, mesh_scan.faces)
    np.testing.assert_array_equal(back.labels, labels)


def test_write_labelled_of_a_read_scan_keeps_the_input_order(tmp_path, body_points, body_labels):
    """Read a float32 file, write labels, read again: the same points in the same order."""
    src = tmp_path / "in.ply"
    write_ply_by_hand(src, body_points, "f4")
    scan = io.read(src)
    back = io.read(io.write_labelled(tmp_path / "out.ply", scan, body_labels))
    np.testing.assert_array_equal(back.points, body_points.astype(np.float32))
    np.testing.assert_array_equal(back.labels, body_labels)


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    points=hnp.arrays(
        np.float64,
        st.tuples(st.integers(1, 40), st.just(3)),
        elements=st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False),
    ),
    data=st.data(),
    text=st.booleans(),
)
def test_write_labelled_round_trip_property(points, data, text, tmp_path_factory):
    labels = data.draw(hnp.arrays(np.int64, len(points), elements=st.integers(-(2**31), 2**31 - 1)))
    folder = tmp_path_factory.mktemp("prop")
    back = io.read(io.write_labelled(folder / "p.ply", io.Scan(points=points), labels, text=text))
    np.testing.assert_array_equal(back.points, points)
    np.testing.assert_array_equal(back.labels, labels)


@pytest.mark.parametrize(
    "labels, match",
    [
        (np.zeros(5, dtype=np.int64), "shape"),
        (np.zeros((600, 1), dtype=np.int64), "shape"),
        (np.zeros(600, dtype=np.float64), "integers"),
        (np.full(600, 2**31, dtype=np.int64), "int32"),
    ],
)
def test_write_labelled_refuses_bad_labels(labels, match, tmp_path, body_scan):
    with pytest.raises(InputError, match=match):
        io.write_labelled(tmp_path / "x.ply", body_scan, labels)
    assert not any(tmp_path.iterdir())


def test_write_labelled_refuses_unknown_kind(tmp_path, body_scan, body_labels):
    with pytest.raises(InputError, match="label_kind"):
        io.write_labelled(tmp_path / "x.ply", body_scan, body_labels, label_kind="segments")


def test_write_scan_round_trip(tmp_path, body_points, rng):
    colors = rng.integers(0, 256, size=body_points.shape).astype(np.uint8)
    normals = rng.normal(size=body_points.shape)
    scan = io.Scan(points=body_points, colors=colors, normals=normals)
    back = io.read(io.write_scan(tmp_path / "g.ply", scan))
    np.testing.assert_array_equal(back.points, body_points)
    np.testing.assert_array_equal(back.colors, colors)
    np.testing.assert_allclose(back.normals, normals.astype(np.float32))
    assert back.labels is None


def test_write_scan_needs_a_ply_name(tmp_path, body_scan):
    with pytest.raises(WriteError, match=r"\.ply"):
        io.write_scan(tmp_path / "g.xyz", body_scan)


# --------------------------------------------------------------------------- atomic writes


def _ply_write_that_dies(fraction: float, exc: BaseException):
    """A replacement for PlyData.write that writes part of the file, then fails (a full disk)."""
    real_write = PlyData.write

    def write(self, stream):
        real_write(self, stream)
        data = Path(stream).read_bytes()
        Path(stream).write_bytes(data[: int(len(data) * fraction)])
        raise exc

    return write


@pytest.mark.parametrize(
    "exc, expected",
    [
        (OSError(errno.ENOSPC, "No space left on device"), WriteError),
        (KeyboardInterrupt(), KeyboardInterrupt),
    ],
    ids=["disk-full", "interrupt"],
)
def test_interrupted_write_leaves_target_untouched(
    exc, expected, tmp_path, monkeypatch, body_scan, body_labels
):
    target = tmp_path / "out.ply"
    target.write_bytes(b"the previous result")
    monkeypatch.setattr(PlyData, "write", _ply_write_that_dies(0.5, exc))
    with pytest.raises(expected):
        io.write_labelled(target, body_scan, body_labels)
    assert target.read_bytes() == b"the previous result"
    assert leftovers(tmp_path, {"out.ply"}) == []


def test_interrupted_first_write_leaves_no_file(tmp_path, monkeypatch, body_scan, body_labels):
    monkeypatch.setattr(
        PlyData, "write", _ply_write_that_dies(0.3, OSError(errno.EIO, "I/O error"))
    )
    with pytest.raises(WriteError, match="cannot write"):
        io.write_labelled(tmp_path / "out.ply", body_scan, body_labels)
    assert leftovers(tmp_path, set()) == []


def test_atomic_path_on_error_and_success(tmp_path):
    target = tmp_path / "t.txt"
    with pytest.raises(RuntimeError):
        with io.atomic_path(target) as tmp:
            assert tmp.parent == tmp_path and tmp != target
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert leftovers(tmp_path, set()) == []
    with io.atomic_path(target) as tmp:
        tmp.write_text("whole")
        assert not target.exists()  # nothing under the target's name before the rename
    assert target.read_text() == "whole"
    assert leftovers(tmp_path, {"t.txt"}) == []


def test_atomic_output_has_the_usual_permissions(tmp_path, body_scan, body_labels):
    umask = os.umask(0o022)
    try:
        path = io.write_labelled(tmp_path / "out.ply", body_scan, body_labels)
    finally:
        os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o644


def test_atomic_path_needs_an_existing_folder(tmp_path):
    with pytest.raises(WriteError, match="does not exist"):
        with io.atomic_path(tmp_path / "missing" / "t.txt"):
            pass


# ------------------------------------------------------------------- never overwrite the input


def test_check_output_path_refuses_the_input(tmp_path, monkeypatch):
    src = tmp_path / "scan.ply"
    src.write_bytes(b"input")
    (tmp_path / "link.ply").symlink_to(src)
    monkeypatch.chdir(tmp_path)
    for out in (src, "scan.ply", tmp_path / "link.ply", tmp_path / "sub" / ".." / "scan.ply"):
        if "sub" in str(out):
            (tmp_path / "sub").mkdir(exist_ok=True)
        with pytest.raises(WriteError, match="refusing to overwrite"):
            io.check_output_path(out, [None, "scan.ply"])
    assert src.read_bytes() == b"input"
    assert io.check_output_path(src, [src], force=True) == src
    assert io.check_output_path(tmp_path / "other.ply", [src]) == tmp_path / "other.ply"


def test_check_output_path_refuses_folders(tmp_path):
    with pytest.raises(WriteError, match="is a directory"):
        io.check_output_path(tmp_path, [])
    with pytest.raises(WriteError, match="does not exist"):
        io.check_output_path(tmp_path / "nope" / "out.ply", [])


# ------------------------------------------------------------------- bad inputs (read level)


def _truncated_binary_ply(path: Path, body_points) -> None:
    write_ply_by_hand(path, body_points)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 100])


def _truncated_ascii_pcd(path: Path, body_points) -> None:
    o3d.io.write_point_cloud(str(path), o3d_cloud(body_points), write_ascii=True)
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[: len(lines) - 50]) + "\n")


def _truncated_binary_pcd(path: Path, body_points) -> None:
    o3d.io.write_point_cloud(str(path), o3d_cloud(body_points))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 40])


def _truncated_off(path: Path, body_points) -> None:
    v, f = body_points[:10], np.array([[0, 1, 2], [2, 3, 4]])
    o3d.io.write_triangle_mesh(str(path), o3d_mesh(v, f))
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:6]) + "\n")


def _ascii_stl(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    facets = [
        "facet normal 0 0 0\nouter loop\n"
        + "".join("vertex %.9g %.9g %.9g\n" % tuple(vertices[i]) for i in tri)
        + "endloop\nendfacet\n"
        for tri in faces
    ]
    path.write_text("solid body\n" + "".join(facets) + "endsolid body\n")


def _truncated_ascii_stl(path: Path, body_points) -> None:
    _ascii_stl(path, body_points, np.arange(30).reshape(10, 3))
    text = path.read_text()
    path.write_text(text[: len(text) // 2])


def _truncated_binary_stl(path: Path, body_points) -> None:
    mesh = o3d_mesh(body_points[:30], np.arange(30).reshape(10, 3))
    mesh.compute_triangle_normals()
    o3d.io.write_triangle_mesh(str(path), mesh)
    data = path.read_bytes()
    path.write_bytes(data[:-120])


BAD_FILES = {
    "truncated-binary-ply": ("x.ply", _truncated_binary_ply, "early end-of-file"),
    "ply-without-xyz": (
        "x.ply",
        lambda p, _: PlyData(
            [PlyElement.describe(np.zeros(3, dtype=[("a", "f4")]), "vertex")]
        ).write(str(p)),
        "lack x, y, z",
    ),
    "ply-without-vertices": (
        "x.ply",
        lambda p, _: PlyData(
            [PlyElement.describe(np.zeros(3, dtype=[("x", "f4")]), "point")]
        ).write(str(p)),
        "no 'vertex' element",
    ),
    "ply-face-out-of-range": (
        "x.ply",
        lambda p, pts: write_ply_by_hand(p, pts[:3], faces=[[0, 1, 3]]),
        "vertex that does not exist",
    ),
    "garbage-ply": (
        "x.ply",
        lambda p, _: p.write_bytes(b"\x00\x01garbage" * 40),
        "not a readable PLY",
    ),
    "garbage-pcd": (
        "x.pcd",
        lambda p, _: p.write_text("hello\nthis is not a point cloud\n"),
        "not a PCD",
    ),
    "truncated-ascii-pcd": ("x.pcd", _truncated_ascii_pcd, "truncated PCD"),
    "truncated-binary-pcd": ("x.pcd", _truncated_binary_pcd, "truncated PCD"),
    "truncated-off": ("x.off", _truncated_off, "truncated OFF"),
    "off-bad-header": ("x.off", lambda p, _: p.write_text("OFF\nthree one zero\n"), "OFF header"),
    "garbage-stl": ("x.stl", lambda p, _: p.write_bytes(b"solid nothing here"), "truncated ASCII"),
    "not-an-stl": ("x.stl", lambda p, _: p.write_bytes(b"PK\x03\x04 zip"), "not an STL"),
    "truncated-ascii-stl": ("x.stl", _truncated_ascii_stl, "truncated ASCII STL"),
    "truncated-binary-stl": ("x.stl", _truncated_binary_stl, "header says 10 triangles"),
    "xyz-text-line": (
        "x.xyz",
        lambda p, _: p.write_text("1 2 3\n4 5 6\n\nhello world\n7 8 9\n"),
        "line 4",
    ),
    "xyz-two-columns": ("x.xyz", lambda p, _: p.write_text("1 2 3\n4 5\n"), "line 2"),
    "xyz-binary": ("x.xyz", lambda p, _: p.write_bytes(bytes(range(256))), "binary content"),
    "obj-bad-vertex": ("x.obj", lambda p, _: p.write_text("v 1 2 3\nv 1 two 3\n"), "line 2"),
    "obj-short-vertex": (
        "x.obj",
        lambda p, _: p.write_text("v 1 2 3\nv 1 2\n"),
        "fewer than three",
    ),
    "obj-index-zero": (
        "x.obj",
        lambda p, _: p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
        "line 4",
    ),
    "obj-face-out-of-range": (
        "x.obj",
        lambda p, _: p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
        "does not exist",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_corrupt_files_are_refused(case, tmp_path, body_points):
    name, make, match = BAD_FILES[case]
    path = tmp_path / name
    make(path, body_points)
    with pytest.raises(ReadError, match=match) as info:
        io.read(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    "name, content",
    [
        (
            "e.ply",
            "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n",
        ),
        ("e.obj", "# no vertices\no nothing\n"),
        ("e.xyz", "\n  \n# only a comment\n"),
        ("e.pts", "0\n"),
        ("e.off", "OFF\n0 0 0\n"),
        (
            "e.pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\n"
            "POINTS 0\nDATA ascii\n",
        ),
    ],
)
def test_files_without_points_are_refused(name, content, tmp_path):
    (tmp_path / name).write_text(content)
    with pytest.raises(ReadError, match="no points"):
        io.read(tmp_path / name)


@pytest.mark.parametrize(
    "name, match",
    [
        ("missing.ply", "no such file"),
        ("empty.xyz", "empty"),
        ("scan.las", "unknown format '.las'"),
        ("noext", "unknown format"),
        ("folder.ply", "directory"),
    ],
)
def test_unreadable_paths(name, match, tmp_path):
    (tmp_path / "empty.xyz").touch()
    (tmp_path / "noext").write_text("1 2 3\n")
    (tmp_path / "scan.las").write_text("1 2 3\n")
    (tmp_path / "folder.ply").mkdir()
    with pytest.raises(ReadError, match=match):
        io.read(tmp_path / name)


# --------------------------------------------------------------------------- landmarks


def _landmarks(rng, keys=LANDMARK_KEYS) -> dict[str, np.ndarray]:
    return {k: rng.normal(size=3) for k in keys}


def test_landmarks_round_trip(tmp_path, rng):
    marks = _landmarks(rng)
    conf = {k: float(i) / 13 for i, k in enumerate(LANDMARK_KEYS)}
    path = io.write_landmarks(
        tmp_path / "l.json",
        marks,
        confidence=conf,
        extra={"candidates": [[1.0, 2.0, 3.0]], "meta": {"t": [1, 2]}},
    )
    payload = json.loads(path.read_text())
    assert list(payload)[:13] == list(LANDMARK_KEYS)
    assert payload["fp1"]["name"] == "left_hand" and payload["fp13"]["name"] == "neck"
    assert payload["fp5"]["confidence"] == pytest.approx(conf["fp5"])
    back = io.read_landmarks(path)
    assert set(back) == set(LANDMARK_KEYS)  # candidates and meta are not landmarks
    for k in LANDMARK_KEYS:
        np.testing.assert_array_equal(back[k], marks[k])


def test_landmark_subset_round_trip(tmp_path, rng):
    marks = _landmarks(rng, ("fp2", "fp11", "fp13"))
    back = io.read_landmarks(io.write_landmarks(tmp_path / "l.json", marks))
    assert set(back) == {"fp2", "fp11", "fp13"}
    np.testing.assert_array_equal(back["fp11"], marks["fp11"])


def test_landmarks_with_a_byte_order_mark(tmp_path):
    (tmp_path / "l.json").write_text('{"fp1": {"xyz": [1, 2, 3]}}', encoding="utf-8-sig")
    np.testing.assert_array_equal(io.read_landmarks(tmp_path / "l.json")["fp1"], [1, 2, 3])


def test_landmarks_by_name_and_bare_lists(tmp_path):
    payload = {
        "left_hand": {"xyz": [1, 2, 3]},
        "neck": [4, 5, 6],
        "fp12": {"name": "waist_line", "xyz": [7, 8, 9]},
        "candidates": [[0, 0, 0]],
        "note": "hello",
    }
    (tmp_path / "l.json").write_text(json.dumps(payload))
    back = io.read_landmarks(tmp_path / "l.json")
    assert set(back) == {"fp1", "fp12", "fp13"}
    np.testing.assert_array_equal(back["fp13"], [4, 5, 6])
    assert back["fp1"].dtype == np.float64


@pytest.mark.parametrize(
    "text, match",
    [
        ("{not json", "not valid JSON"),
        ("[[1, 2, 3]]", "should be an object"),
        ('{"candidates": []}', "holds no landmarks"),
        ('{"fp1": {"xyz": [1, 2]}}', "3 finite numbers"),
        ('{"fp1": {"xyz": [1, 2, NaN]}}', "3 finite numbers"),
        ('{"fp1": {"xyz": ["a", "b", "c"]}}', "numeric"),
        ('{"fp1": {"name": "left_hand"}}', "3 finite numbers"),
        ('{"fp1": [1, 2, 3], "left_hand": [1, 2, 3]}', "given twice"),
    ],
)
def test_malformed_landmarks(text, match, tmp_path):
    (tmp_path / "l.json").write_text(text)
    with pytest.raises(ReadError, match=match):
        io.read_landmarks(tmp_path / "l.json")


def test_landmarks_missing_or_a_folder(tmp_path):
    with pytest.raises(ReadError, match="no such file"):
        io.read_landmarks(tmp_path / "none.json")
    (tmp_path / "dir.json").mkdir()
    with pytest.raises(ReadError, match="cannot read"):
        io.read_landmarks(tmp_path / "dir.json")


@pytest.mark.parametrize(
    "marks, extra, match",
    [
        ({"fp14": [0, 0, 0]}, None, "unknown landmark"),
        ({"left_hand": [0, 0, 0]}, None, "unknown landmark"),
        ({"fp1": [0, 0]}, None, "3 finite"),
        ({"fp1": [0, np.inf, 0]}, None, "3 finite"),
        ({"fp1": [0, 0, 0]}, {"fp1": 1}, "clashes"),
    ],
)
def test_write_landmarks_refuses(marks, extra, match, tmp_path):
    with pytest.raises(InputError, match=match):
        io.write_landmarks(tmp_path / "l.json", marks, extra=extra)
    assert not (tmp_path / "l.json").exists()


def test_landmark_names_match_the_spec():
    assert LANDMARK_NAMES["fp3"] == "left_underarm" and LANDMARK_NAMES["fp11"] == "perineum"
