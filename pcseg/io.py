"""Reading scans and writing labelled results (the file contracts of SPEC.md).

Every input format lands in one in-memory type, :class:`Scan`. PLY goes through
plyfile, which keeps every property of every type (Open3D's readers drop or
skip some); PCD, STL and OFF go through Open3D; text clouds and OBJ are parsed
here, because Open3D returns an empty result for a vertex-only OBJ without
raising. An empty read is always an error. Every write is atomic: a temporary
file beside the target, then a rename.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Mapping

import numpy as np

from .errors import InputError, ReadError, WriteError
from .parts import LANDMARK_KEYS, LANDMARK_NAMES, label_colors

__all__ = [
    "Scan",
    "SUPPORTED_SUFFIXES",
    "read",
    "write_labelled",
    "write_scan",
    "read_landmarks",
    "write_landmarks",
    "write_json",
    "to_jsonable",
    "atomic_path",
    "check_output_path",
]

log = logging.getLogger(__name__)

SUPPORTED_SUFFIXES = (".ply", ".pcd", ".xyz", ".pts", ".txt", ".obj", ".stl", ".off")

#: PLY comment that records what the ``label`` property holds.
LABEL_KIND_COMMENT = "pcseg label_kind"


@dataclass
class Scan:
    """A scan as read from a file.

    Attributes
    ----------
    points : (n, 3) float64
        Point (or mesh vertex) coordinates, in the file's units and axes.
    faces : (m, 3) int64 or None
        Triangles of a mesh (polygons are fan-triangulated), else None.
    normals : (n, 3) float64 or None
        Per-point normals when the file has them.
    colors : (n, 3) uint8 or None
        Per-point RGB colours when the file has them.
    labels : (n,) int64 or None
        The integer ``label`` property of a labelled PLY.
    label_kind : str or None
        ``"parts"`` or ``"clusters"`` when the file records it.
    path : Path or None
        Where the scan was read from.
    """

    points: np.ndarray
    faces: np.ndarray | None = None
    normals: np.ndarray | None = None
    colors: np.ndarray | None = None
    labels: np.ndarray | None = None
    label_kind: str | None = None
    path: Path | None = None
    comments: list[str] = field(default_factory=list)

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def is_mesh(self) -> bool:
        return self.faces is not None and len(self.faces) > 0


# --------------------------------------------------------------------------- reading


def read(path: str | os.PathLike) -> Scan:
    """Read a scan from any supported format.

    Parameters
    ----------
    path : str or path-like
        A PLY, PCD, XYZ/PTS/TXT, OBJ, STL or OFF file.

    Returns
    -------
    scan : Scan
        Points (and faces, normals, colours, labels where present).

    Raises
    ------
    ReadError
        The file is missing, of an unknown format, corrupt or holds no points.
    """
    path = Path(path)
    if not path.exists():
        raise ReadError(f"{path}: no such file")
    if path.is_dir():
        raise ReadError(f"{path}: is a directory, not a scan file")
    suffix = path.suffix.lower()
    readers = {
        ".ply": _read_ply,
        ".pcd": _read_pcd,
        ".xyz": _read_text_cloud,
        ".pts": _read_text_cloud,
        ".txt": _read_text_cloud,
        ".obj": _read_obj,
        ".stl": _read_stl,
        ".off": _read_off,
    }
    if suffix not in readers:
        raise ReadError(
            f"{path}: unknown format {suffix or '(no suffix)'!r}; "
            f"supported: {', '.join(SUPPORTED_SUFFIXES)}"
        )
    if path.stat().st_size == 0:
        raise ReadError(f"{path}: the file is empty")
    try:
        scan = readers[suffix](path)
    except OSError as exc:  # e.g. permission denied
        raise ReadError(f"{path}: cannot read ({exc.strerror or exc})") from None
    scan.path = path
    if scan.n_points == 0:
        raise ReadError(f"{path}: holds no points (empty or corrupt {suffix[1:].upper()} file)")
    scan.points = np.ascontiguousarray(scan.points, dtype=np.float64)
    if scan.faces is not None:
        _check_faces(path, scan.faces, scan.n_points)
    return scan


def _check_faces(path: Path, faces: np.ndarray, n_points: int) -> None:
    if len(faces) and (faces.min() < 0 or faces.max() >= n_points):
        raise ReadError(f"{path}: a face refers to a vertex that does not exist (corrupt file)")


def _read_ply(path: Path) -> Scan:
    from plyfile import PlyData, PlyParseError

    try:
        ply = PlyData.read(str(path))
    except (PlyParseError, ValueError, TypeError, EOFError, IndexError, KeyError, OSError) as exc:
        raise ReadError(f"{path}: not a readable PLY file ({exc})") from None
    except Exception as exc:  # plyfile raises bare numpy errors on truncated bodies
        raise ReadError(f"{path}: corrupt PLY file ({type(exc).__name__}: {exc})") from None
    names = [el.name for el in ply.elements]
    if "vertex" not in names:
        raise ReadError(f"{path}: PLY file has no 'vertex' element")
    vertex = ply["vertex"].data
    props = vertex.dtype.names or ()
    if not {"x", "y", "z"} <= set(props):
        raise ReadError(f"{path}: PLY vertices lack x, y, z properties (have {', '.join(props)})")
    points = np.column_stack([vertex[a].astype(np.float64) for a in "xyz"])
    scan = Scan(points=points, comments=list(ply.comments))
    for triple in (("nx", "ny", "nz"), ("normal_x", "normal_y", "normal_z")):
        if set(triple) <= set(props):
            scan.normals = np.column_stack([vertex[a].astype(np.float64) for a in triple])
            break
    colour_names = (("red", "green", "blue"), ("r", "g", "b"))
    colour_names += (("diffuse_red", "diffuse_green", "diffuse_blue"),)
    for triple in colour_names:
        if set(triple) <= set(props):
            cols = np.column_stack([vertex[a] for a in triple])
            if np.issubdtype(cols.dtype, np.floating):
                cols = np.round(cols * 255.0 if cols.max(initial=0) <= 1.0 else cols)
                cols = np.clip(cols, 0, 255)
            elif cols.max(initial=0) > 255:  # 16-bit colours (e.g. PDAL from LAS): rescale
                cols = np.round(np.clip(cols, 0, 65535) * (255.0 / 65535.0))
            scan.colors = np.clip(cols, 0, 255).astype(np.uint8)
            break
    if "label" in props:
        labels = vertex["label"]
        if not np.issubdtype(labels.dtype, np.integer):
            if not np.all(np.isfinite(labels)) or np.any(labels != np.round(labels)):
                raise ReadError(f"{path}: the 'label' property holds non-integer values")
        scan.labels = labels.astype(np.int64)
    for comment in ply.comments:
        if comment.startswith(LABEL_KIND_COMMENT):
            scan.label_kind = comment[len(LABEL_KIND_COMMENT) :].strip() or None
    if "face" in names:
        face = ply["face"].data
        fprops = face.dtype.names or ()
        key = "vertex_indices" if "vertex_indices" in fprops else "vertex_index"
        if key not in fprops:
            raise ReadError(f"{path}: PLY faces lack a vertex_indices property")
        scan.faces = _triangulate(list(face[key]))
    return scan


def _triangulate(polygons: list) -> np.ndarray:
    """Fan-triangulate polygons given as index sequences; returns (m, 3) int64."""
    if not polygons:
        return np.empty((0, 3), dtype=np.int64)
    lengths = np.fromiter((len(p) for p in polygons), dtype=np.int64, count=len(polygons))
    if np.all(lengths == 3):
        return np.asarray(np.stack(polygons), dtype=np.int64).reshape(-1, 3)
    tris = []
    for poly in polygons:
        poly = np.asarray(poly, dtype=np.int64)
        for i in range(1, len(poly) - 1):
            tris.append((poly[0], poly[i], poly[i + 1]))
    return np.asarray(tris, dtype=np.int64).reshape(-1, 3)


@contextlib.contextmanager
def _quiet_open3d() -> Iterator[object]:
    import open3d as o3d

    previous = o3d.utility.get_verbosity_level()
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    try:
        yield o3d
    finally:
        o3d.utility.set_verbosity_level(previous)


def _pcd_header(path: Path) -> tuple[int, str, int]:
    """Parse and check a PCD header: (declared points, DATA kind, bytes after the header).

    Open3D fills the points a truncated ASCII PCD lacks with uninitialised
    memory and raises nothing, so the body is checked against the header here.
    """
    with open(path, "rb") as fh:
        head = fh.read(1 << 16)
    fields: dict[str, list[str]] = {}
    offset = 0
    for raw in head.split(b"\n"):
        offset += len(raw) + 1
        tokens = raw.decode("ascii", errors="replace").split()
        if not tokens or tokens[0].startswith("#"):
            continue
        fields[tokens[0].upper()] = tokens[1:]
        if tokens[0].upper() == "DATA":
            break
    else:
        raise ReadError(f"{path}: not a PCD file (no header ending in a DATA line)")
    try:
        if "POINTS" in fields:
            declared = int(fields["POINTS"][0])
        else:
            declared = int(fields["WIDTH"][0]) * int(fields["HEIGHT"][0])
        sizes = [int(v) for v in fields.get("SIZE", [])]
        counts = [int(v) for v in fields.get("COUNT", ["1"] * len(sizes))]
        kind = fields["DATA"][0].lower()
    except (KeyError, IndexError, ValueError):
        raise ReadError(f"{path}: corrupt PCD header (POINTS, SIZE or DATA unreadable)") from None
    body = path.stat().st_size - offset
    if kind == "ascii":
        with open(path, "rb") as fh:
            fh.seek(min(offset, path.stat().st_size))
            rows = sum(1 for line in fh if line.strip())
        if rows < declared:
            raise ReadError(f"{path}: truncated PCD file ({rows} of {declared} points present)")
    elif kind == "binary":
        needed = declared * sum(s * c for s, c in zip(sizes, counts, strict=False))
        if body < needed:
            raise ReadError(f"{path}: truncated PCD file ({body} of {needed} data bytes present)")
    return declared, kind, body


def _read_pcd(path: Path) -> Scan:
    declared, _, _ = _pcd_header(path)
    with _quiet_open3d() as o3d:
        cloud = o3d.io.read_point_cloud(str(path), format="pcd")
    points = np.asarray(cloud.points)
    if len(points) and len(points) != declared:
        raise ReadError(
            f"{path}: corrupt PCD file (header says {declared} points, read {len(points)})"
        )
    scan = Scan(points=points)
    if cloud.has_normals():
        scan.normals = np.asarray(cloud.normals).copy()
    if cloud.has_colors():
        scan.colors = np.clip(np.round(np.asarray(cloud.colors) * 255), 0, 255).astype(np.uint8)
    return scan


def _read_stl(path: Path) -> Scan:
    """STL through Open3D, after checking the file is whole; shared corners merged.

    Open3D reads the facets of a truncated ASCII STL that are there and
    raises nothing; a binary STL's size is fixed by its triangle count.
    STL stores every triangle's corners separately, so the mesh comes back
    as a triangle soup; corners with identical coordinates are merged into
    one vertex (in order of first appearance) so that the mesh is connected.
    """
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(84)
        fh.seek(max(0, size - 1024))
        tail = fh.read()
    declared = int.from_bytes(head[80:84], "little") if len(head) == 84 else -1
    if declared >= 0 and size >= 84 + 50 * declared and not (declared == 0 and size > 84):
        return _merge_corners(_read_open3d_mesh(path))  # binary (its header may say 'solid')
    if head.lstrip().lower().startswith(b"solid"):
        if b"endsolid" not in tail.lower():
            raise ReadError(f"{path}: truncated ASCII STL file (no closing 'endsolid')")
        return _merge_corners(_read_open3d_mesh(path))
    if declared >= 0:
        raise ReadError(
            f"{path}: truncated binary STL file (header says {declared} triangles, "
            f"the file holds {(size - 84) // 50})"
        )
    raise ReadError(f"{path}: not an STL file")


def _merge_corners(scan: Scan) -> Scan:
    """Merge vertices with identical coordinates, keeping first-appearance order."""
    if scan.faces is None or scan.n_points == 0:
        return scan
    pts = scan.points
    order = np.lexsort((pts[:, 2], pts[:, 1], pts[:, 0]))  # stable: ties keep file order
    starts = np.ones(len(pts), dtype=bool)
    starts[1:] = np.any(pts[order[1:]] != pts[order[:-1]], axis=1)
    group = np.empty(len(pts), dtype=np.int64)
    group[order] = np.cumsum(starts) - 1
    first = order[starts]  # the first vertex of each group, in file order
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    keep = np.sort(first)
    scan.faces = rank[group][scan.faces]
    scan.points = scan.points[keep]
    if scan.colors is not None:
        scan.colors = scan.colors[keep]
    if scan.normals is not None:
        scan.normals = scan.normals[keep]
    return scan


def _read_open3d_mesh(path: Path) -> Scan:
    with _quiet_open3d() as o3d:
        mesh = o3d.io.read_triangle_mesh(str(path))
    points = np.asarray(mesh.vertices).copy()
    faces = np.asarray(mesh.triangles, dtype=np.int64).copy()
    scan = Scan(points=points, faces=faces if len(faces) else None)
    if mesh.has_vertex_colors():
        cols = np.round(np.asarray(mesh.vertex_colors) * 255)
        scan.colors = np.clip(cols, 0, 255).astype(np.uint8)
    return scan


def _read_off(path: Path) -> Scan:
    """ASCII OFF (also COFF/NOFF): ``[C]OFF``, ``nv nf ne``, vertex lines, face lines.

    Parsed here because Open3D returns uninitialised vertices, without an
    error, for a truncated OFF file.
    """
    try:
        text = path.read_text(encoding="utf-8-sig", errors="strict")
    except UnicodeDecodeError:
        raise ReadError(f"{path}: not an ASCII OFF file (binary content)") from None
    lines = [ln.split("#", 1)[0].strip() for ln in text.splitlines()]
    lines = [ln for ln in lines if ln]
    if not lines:
        return Scan(points=np.empty((0, 3)))
    head = lines[0].split()
    keyword = head[0].upper() if head[0].upper().endswith("OFF") else ""
    if keyword:
        if "BINARY" in (t.upper() for t in head[1:]):
            raise ReadError(f"{path}: binary OFF is not supported; convert it to ASCII OFF or PLY")
        head, rest = head[1:], lines[1:]
        if not head and rest:
            head, rest = rest[0].split(), rest[1:]
    else:
        rest = lines[1:]
    try:
        n_vertices, n_faces = int(head[0]), int(head[1])
    except (IndexError, ValueError):
        raise ReadError(f"{path}: corrupt OFF header (expected 'nv nf ne' counts)") from None
    if n_vertices < 0 or n_faces < 0 or len(rest) < n_vertices + n_faces:
        raise ReadError(
            f"{path}: truncated OFF file (header declares {n_vertices} vertices and "
            f"{n_faces} faces; {len(rest)} data lines present)"
        )
    if n_vertices == 0:
        return Scan(points=np.empty((0, 3)))
    try:
        table = np.loadtxt(rest[:n_vertices], dtype=np.float64, ndmin=2)
    except ValueError:
        raise ReadError(f"{path}: malformed vertex line in OFF file") from None
    if table.shape[1] < 3:
        raise ReadError(f"{path}: an OFF vertex has fewer than three coordinates")
    scan = Scan(points=table[:, :3].copy())
    if n_faces:
        scan.faces = _off_faces(path, rest[n_vertices : n_vertices + n_faces])
    # vertex line: x y z [nx ny nz if N] [r g b [a] if C] (the [ST][C][N]OFF keyword)
    flags = keyword[:-3]
    first = 6 if "N" in flags else 3
    if "N" in flags and table.shape[1] >= 6:
        scan.normals = table[:, 3:6].copy()
    if "C" in flags and table.shape[1] >= first + 3:
        cols = table[:, first : first + 3]
        cols = np.round(cols * 255 if cols.max() <= 1 else cols)
        scan.colors = np.clip(cols, 0, 255).astype(np.uint8)
    return scan


def _off_faces(path: Path, lines: list[str]) -> np.ndarray:
    """Face lines ``k i1 ... ik [colour]`` to fan-triangulated (m, 3) int64."""
    try:  # fast path: every face has the same number of vertices (and of colour values)
        table = np.loadtxt(lines, dtype=np.float64, ndmin=2)
        k = int(table[0, 0])
        if k >= 3 and np.all(table[:, 0] == k) and table.shape[1] >= k + 1:
            polys = table[:, 1 : k + 1]
            if np.all(polys == np.round(polys)):
                polys = polys.astype(np.int64)
                fans = [polys[:, [0, i, i + 1]] for i in range(1, k - 1)]
                return np.stack(fans, axis=1).reshape(-1, 3)
    except ValueError:
        pass  # mixed polygon sizes: line by line
    polygons = []
    try:
        for line in lines:
            tokens = line.split()
            k = int(tokens[0])
            if k < 3 or len(tokens) < k + 1:
                raise ValueError
            polygons.append([int(v) for v in tokens[1 : k + 1]])
    except ValueError:
        raise ReadError(f"{path}: malformed face line in OFF file") from None
    return _triangulate(polygons)


def _read_text_cloud(path: Path) -> Scan:
    """XYZ / PTS / TXT: one point a line, ``x y z [...]``, spaces or commas.

    Leading lines that are not three numbers (a PTS point count, a header) are
    skipped; any later malformed line is an error naming its line number.
    """
    try:
        with open(path, "r", encoding="utf-8-sig", errors="strict") as fh:
            text = fh.read()
    except UnicodeDecodeError:
        raise ReadError(f"{path}: not a text point file (binary content)") from None
    lines = text.splitlines()
    delimiter = _sniff_delimiter(lines[:20])
    start = 0
    while start < len(lines) and start < 20 and _numbers_in(lines[start], delimiter) < 3:
        start += 1
    numbered = [
        (lineno, ln)
        for lineno, ln in enumerate(lines[start:], start + 1)
        if ln.strip() and not ln.lstrip().startswith("#")
    ]
    body = [ln for _, ln in numbered]
    if not body:
        return Scan(points=np.empty((0, 3)))
    ncols = len(body[0].replace(",", " ").split())
    try:
        table = np.loadtxt(body, delimiter=delimiter, ndmin=2, dtype=np.float64)
    except ValueError:
        # loadtxt counts rows of the body, not lines of the file: find the line to name
        for lineno, ln in numbered:
            fields = ln.split(delimiter) if delimiter else ln.split()
            try:
                [float(f) for f in fields]
                ok = len(fields) == ncols
            except ValueError:
                ok = False
            if not ok:
                raise ReadError(
                    f"{path}: line {lineno} is not {ncols} numbers like the lines before it: "
                    f"{ln.strip()[:60]!r}"
                ) from None
        raise ReadError(f"{path}: malformed text point file") from None
    if table.shape[1] < 3:
        raise ReadError(f"{path}: each line needs at least x y z (found {ncols} columns)")
    scan = Scan(points=table[:, :3].copy())
    # x y z r g b  or  x y z intensity r g b (PTS): integer colours 0..255
    if table.shape[1] in (6, 7):
        cols = table[:, -3:]
        if np.all((cols >= 0) & (cols <= 255)) and np.all(cols == np.round(cols)):
            scan.colors = cols.astype(np.uint8)
    return scan


def _sniff_delimiter(lines: list[str]) -> str | None:
    """Comma if the first line of numbers uses commas (a header's commas do not count)."""
    for line in lines:
        if _numbers_in(line.replace(",", " "), None) >= 3:
            return "," if "," in line else None
    return None


def _numbers_in(line: str, delimiter: str | None) -> int:
    parts = line.split(delimiter) if delimiter else line.split()
    count = 0
    for part in parts:
        try:
            float(part)
        except ValueError:
            return count if count >= 3 else 0
        count += 1
    return count


def _read_obj(path: Path) -> Scan:
    vertices: list[list[float]] = []
    colors: list[list[float]] = []
    polygons: list[list[int]] = []
    try:
        with open(path, "r", encoding="utf-8-sig", errors="replace") as fh:
            for lineno, line in enumerate(fh, 1):  # noqa: B007 (named in the error)
                tokens = line.split()  # any whitespace: some exporters use tabs
                if tokens and tokens[0] == "v":
                    values = tokens[1:]
                    vertices.append([float(v) for v in values[:3]])
                    if len(values) >= 6:
                        colors.append([float(v) for v in values[3:6]])
                elif tokens and tokens[0] == "f":
                    idx = [int(tok.split("/")[0]) for tok in tokens[1:]]
                    if 0 in idx:
                        raise ValueError("OBJ indices start at 1")
                    polygons.append([i - 1 if i > 0 else len(vertices) + i for i in idx])
    except (ValueError, IndexError):
        raise ReadError(f"{path}: malformed OBJ line {lineno}") from None
    if vertices and any(len(v) != 3 for v in vertices):
        raise ReadError(f"{path}: an OBJ vertex has fewer than three coordinates")
    scan = Scan(points=np.asarray(vertices, dtype=np.float64).reshape(-1, 3))
    if polygons:
        if any(len(p) < 3 for p in polygons):
            raise ReadError(f"{path}: an OBJ face has fewer than three vertices")
        scan.faces = _triangulate(polygons)
    if colors and len(colors) == len(vertices):
        cols = np.asarray(colors)
        cols = np.round(cols * 255 if cols.max() <= 1 else cols)
        scan.colors = np.clip(cols, 0, 255).astype(np.uint8)
    return scan


# --------------------------------------------------------------------------- writing


def check_output_path(output: str | os.PathLike, inputs: list, force: bool = False) -> Path:
    """Refuse an output path that is one of the inputs, unless ``force``.

    Parameters
    ----------
    output : path-like
        The file about to be written.
    inputs : list of path-like
        Files the command reads.
    force : bool
        Allow overwriting an input anyway.

    Returns
    -------
    output : Path
    """
    output = Path(output)
    if not force:
        for inp in inputs:
            if inp is None:
                continue
            inp = Path(inp)
            if output.exists() and inp.exists() and os.path.samefile(output, inp):
                raise WriteError(
                    f"{output}: is the input file; refusing to overwrite it "
                    "(choose another -o, or pass --force)"
                )
    if output.is_dir():
        raise WriteError(f"{output}: is a directory; give a file name")
    parent = output.parent if str(output.parent) else Path(".")
    if not parent.exists():
        raise WriteError(f"{output}: folder {parent} does not exist")
    return output


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success.

    If the body raises (or the process dies), ``target`` is left as it was and
    the temporary file is removed (or, on a hard kill, left under a hidden
    ``.name.*.tmp`` name, never under the target's name).
    """
    target = Path(target)
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.exists():
        raise WriteError(f"{target}: folder {parent} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=parent)
    # mkstemp makes the file 0600; give the output the mode a plain open() would
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        with open(tmp_path, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def _ply_vertex_table(
    points: np.ndarray,
    labels: np.ndarray | None = None,
    colors: np.ndarray | None = None,
    normals: np.ndarray | None = None,
) -> np.ndarray:
    fields = [("x", "f8"), ("y", "f8"), ("z", "f8")]
    if normals is not None:
        fields += [("nx", "f4"), ("ny", "f4"), ("nz", "f4")]
    if labels is not None:
        fields += [("label", "i4")]
    if colors is not None:
        fields += [("red", "u1"), ("green", "u1"), ("blue", "u1")]
    table = np.empty(len(points), dtype=fields)
    table["x"], table["y"], table["z"] = points.T
    if normals is not None:
        table["nx"], table["ny"], table["nz"] = np.asarray(normals, dtype=np.float32).T
    if labels is not None:
        table["label"] = labels
    if colors is not None:
        table["red"], table["green"], table["blue"] = np.asarray(colors, dtype=np.uint8).T
    return table


def _write_ply(
    path: Path,
    vertex_table: np.ndarray,
    faces: np.ndarray | None,
    comments: list[str],
    text: bool = False,
) -> None:
    from plyfile import PlyData, PlyElement

    elements = [PlyElement.describe(vertex_table, "vertex")]
    if faces is not None and len(faces):
        face_table = np.empty(len(faces), dtype=[("vertex_indices", "i4", (3,))])
        face_table["vertex_indices"] = faces
        elements.append(PlyElement.describe(face_table, "face"))
    ply = PlyData(elements, text=text, byte_order="<", comments=comments)
    try:
        with atomic_path(path) as tmp:
            ply.write(str(tmp))
    except OSError as exc:
        raise WriteError(f"{path}: cannot write ({exc.strerror or exc})") from None


def write_labelled(
    path: str | os.PathLike,
    scan: Scan,
    labels: np.ndarray,
    label_kind: str = "parts",
    comments: list[str] | None = None,
    text: bool = False,
) -> Path:
    """Write the labelled PLY of SPEC.md: the scan's points, ``label`` and part colours.

    Parameters
    ----------
    path : path-like
        Output ``.ply`` file (written atomically).
    scan : Scan
        The input: its points (mesh: vertices and faces) are written unchanged,
        in their order.
    labels : (n,) int
        One label per point: part ids 0..11, or cluster ids for a baseline.
    label_kind : {"parts", "clusters"}
        What the labels are; recorded as a PLY comment.
    comments : list of str, optional
        More PLY header comments.
    text : bool
        Write ASCII instead of binary little-endian.

    Returns
    -------
    path : Path
    """
    path = Path(path)
    labels = np.asarray(labels)
    if labels.shape != (scan.n_points,):
        raise InputError(
            f"labels should have shape ({scan.n_points},), one per point; shape is {labels.shape}"
        )
    if not np.issubdtype(labels.dtype, np.integer):
        raise InputError(f"labels should be integers, dtype is {labels.dtype}")
    info = np.iinfo(np.int32)
    if len(labels) and (labels.min() < info.min or labels.max() > info.max):
        raise InputError(
            "labels should fit the PLY int property (int32); "
            f"range is {labels.min()}..{labels.max()}"
        )
    if label_kind not in ("parts", "clusters"):
        raise InputError(f"label_kind should be 'parts' or 'clusters', is {label_kind!r}")
    table = _ply_vertex_table(scan.points, labels=labels, colors=label_colors(labels))
    header = [f"{LABEL_KIND_COMMENT} {label_kind}"] + list(comments or [])
    _write_ply(path, table, scan.faces, header, text=text)
    return path


def write_scan(path: str | os.PathLike, scan: Scan, text: bool = False) -> Path:
    """Write a scan's geometry (points, faces, normals, colours; no labels) as PLY.

    Parameters
    ----------
    path : path-like
        Output ``.ply`` file (written atomically).
    scan : Scan
    text : bool
        Write ASCII instead of binary little-endian.
    """
    path = Path(path)
    if path.suffix.lower() != ".ply":
        raise WriteError(f"{path}: pcseg writes PLY files; give a .ply name")
    table = _ply_vertex_table(scan.points, colors=scan.colors, normals=scan.normals)
    _write_ply(path, table, scan.faces, list(scan.comments), text=text)
    return path


def to_jsonable(value: object) -> object:
    """Numpy scalars and arrays to Python; NaN and inf to None (JSON has neither)."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_json(path: str | os.PathLike, payload: object) -> Path:
    """Write ``payload`` as indented JSON, atomically.

    Numpy values become Python numbers and lists; NaN and inf become null.
    """
    path = Path(path)
    try:
        with atomic_path(path) as tmp:
            with open(tmp, "w", encoding="utf-8") as fh:
                json.dump(to_jsonable(payload), fh, indent=2, allow_nan=False)
                fh.write("\n")
    except OSError as exc:
        raise WriteError(f"{path}: cannot write ({exc.strerror or exc})") from None
    return path


# --------------------------------------------------------------------------- landmarks


def write_landmarks(
    path: str | os.PathLike,
    landmarks: Mapping[str, np.ndarray],
    confidence: Mapping[str, float] | None = None,
    extra: Mapping[str, object] | None = None,
) -> Path:
    """Write landmarks as SPEC.md's JSON: ``{"fp1": {"name", "xyz"}, ...}``.

    Parameters
    ----------
    path : path-like
        Output ``.json`` file (written atomically).
    landmarks : mapping of str to (3,) float
        Landmark key (``fp1`` ... ``fp13``) to position, in input coordinates.
    confidence : mapping of str to float, optional
        Per-landmark confidence in [0, 1].
    extra : mapping, optional
        More top-level entries (e.g. ``"candidates"``, ``"meta"``).
    """
    payload: dict[str, object] = {}
    for key in LANDMARK_KEYS:
        if key not in landmarks:
            continue
        xyz = np.asarray(landmarks[key], dtype=np.float64)
        if xyz.shape != (3,) or not np.all(np.isfinite(xyz)):
            raise InputError(f"landmark {key} should be 3 finite numbers, is {xyz.tolist()}")
        entry: dict[str, object] = {"name": LANDMARK_NAMES[key], "xyz": [float(v) for v in xyz]}
        if confidence is not None and key in confidence:
            entry["confidence"] = float(confidence[key])
        payload[key] = entry
    unknown = set(landmarks) - set(LANDMARK_KEYS)
    if unknown:
        raise InputError(f"unknown landmark keys: {', '.join(sorted(unknown))}")
    for key, value in (extra or {}).items():
        if key in payload:
            raise InputError(f"extra entry {key!r} clashes with a landmark key")
        payload[key] = value
    return write_json(path, payload)


def read_landmarks(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a landmarks JSON (any subset of ``fp1`` ... ``fp13``).

    Entries may be keyed by ``fpN`` or by the landmark's name (``left_hand``);
    other top-level entries (candidates, metadata) are ignored.

    Returns
    -------
    landmarks : dict of str to (3,) float64
        Landmark key to position.
    """
    path = Path(path)
    if not path.exists():
        raise ReadError(f"{path}: no such file")
    try:
        payload = json.loads(path.read_text(encoding="utf-8-sig"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ReadError(f"{path}: not valid JSON ({exc})") from None
    except OSError as exc:
        raise ReadError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if not isinstance(payload, dict):
        raise ReadError(f"{path}: landmarks JSON should be an object keyed fp1..fp13")
    by_name = {name: key for key, name in LANDMARK_NAMES.items()}
    landmarks: dict[str, np.ndarray] = {}
    for raw_key, entry in payload.items():
        key = raw_key if raw_key in LANDMARK_NAMES else by_name.get(raw_key)
        if key is None:
            continue
        xyz = entry.get("xyz") if isinstance(entry, dict) else entry
        try:
            xyz = np.asarray(xyz, dtype=np.float64)
        except (TypeError, ValueError):
            raise ReadError(f"{path}: landmark {raw_key} has no numeric 'xyz'") from None
        if xyz.shape != (3,) or not np.all(np.isfinite(xyz)):
            raise ReadError(f"{path}: landmark {raw_key} 'xyz' should be 3 finite numbers")
        if key in landmarks:
            raise ReadError(f"{path}: landmark {key} is given twice")
        landmarks[key] = xyz
    if not landmarks:
        raise ReadError(f"{path}: holds no landmarks (expected keys fp1..fp13)")
    return landmarks
