"""Reading and writing meshes and per-vertex fields.

OBJ, OFF, PLY (ASCII and binary) and STL are read by small vectorised readers here because vertex
order matters (sources are vertex indices): meshio refuses OBJ files with per-corner texture
coordinates and trimesh reorders or drops vertices. Any other format goes to meshio when it is
installed (``pip install geodesia[io]``). Polygons are fan-triangulated.

Fields are saved as PLY vertex properties or VTK point data (MeshLab and ParaView show both),
and on their own as .npy, .txt or .csv.
"""

from __future__ import annotations

import os
from pathlib import Path as FilePath
from typing import Any, Mapping

import numpy as np

from .errors import InputError, MeshError
from .mesh import TriangleMesh

__all__ = ["load", "save", "save_field", "read_arrays"]

_NATIVE = (".obj", ".off", ".ply", ".stl")


def load(path: str | os.PathLike, **mesh_options: Any) -> TriangleMesh:
    """Read a triangle mesh keeping the file's vertex order.

    Raises
    ------
    MeshError
        The file does not exist, cannot be parsed, holds no faces, or holds non-polygon cells.
    """
    vertices, faces = read_arrays(path)
    return TriangleMesh(vertices, faces, **mesh_options)


def read_arrays(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices, faces)`` arrays of a mesh file, without validation."""
    p = FilePath(path)
    if not p.is_file():
        raise MeshError(f"load: {str(p)!r} does not exist or is not a file")
    ext = p.suffix.lower()
    try:
        if ext in _NATIVE:
            data = p.read_bytes()
            reader = {".obj": _read_obj, ".off": _read_off, ".ply": _read_ply, ".stl": _read_stl}[ext]
            vertices, faces = reader(data)
        else:
            vertices, faces = _read_meshio(p)
    except MeshError:
        raise
    except (ValueError, IndexError, KeyError, UnicodeDecodeError, OverflowError) as exc:
        raise MeshError(f"load: cannot parse {str(p)!r} as {ext or 'a mesh'}: {exc}") from None
    if len(faces) == 0:
        raise MeshError(f"load: {str(p)!r} holds no faces")
    return vertices, faces


def _triangulate(polygons: list[list[int]]) -> np.ndarray:
    """Fan-triangulate polygons of any size, vectorised per polygon size."""
    by_size: dict[int, list[list[int]]] = {}
    for poly in polygons:
        by_size.setdefault(len(poly), []).append(poly)
    out = []
    for size, polys in sorted(by_size.items()):
        if size < 3:
            raise MeshError(f"load: a face has only {size} vertices")
        a = np.asarray(polys, dtype=np.int64)
        for k in range(1, size - 1):
            out.append(a[:, [0, k, k + 1]])
    return np.concatenate(out) if out else np.zeros((0, 3), np.int64)


def _read_obj(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    vertices: list[list[str]] = []
    polygons: list[list[int]] = []
    for line in data.decode("utf-8", errors="replace").splitlines():
        if line.startswith("v "):
            vertices.append(line.split()[1:4])
        elif line.startswith("f "):
            n = len(vertices)
            # "f 1/2/3 4//6 -1": the position index is the first number; negative = relative
            idx = [int(tok.split("/", 1)[0]) for tok in line.split()[1:]]
            polygons.append([i - 1 if i > 0 else n + i for i in idx])
    v = np.array(vertices, dtype=np.float64) if vertices else np.zeros((0, 3))
    return v, _triangulate(polygons)


def _tokens_without_comments(text: str) -> list[list[str]]:
    rows = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            rows.append(line.split())
    return rows


def _read_off(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    rows = _tokens_without_comments(data.decode("utf-8", errors="replace"))
    if not rows or not rows[0][0].endswith("OFF"):
        raise MeshError("load: OFF file must start with 'OFF'")
    header = rows[0][1:] if len(rows[0]) > 1 else rows[1]
    body = rows[1:] if len(rows[0]) > 1 else rows[2:]
    nv, nf = int(header[0]), int(header[1])
    v = np.array([r[:3] for r in body[:nv]], dtype=np.float64).reshape(-1, 3)
    if len(v) != nv:
        raise MeshError(f"load: OFF file announces {nv} vertices but holds {len(v)}")
    polys = [[int(x) for x in r[1 : 1 + int(r[0])]] for r in body[nv : nv + nf]]
    if len(polys) != nf:
        raise MeshError(f"load: OFF file announces {nf} faces but holds {len(polys)}")
    return v, _triangulate(polys)


_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
    "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}


def _read_ply(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise MeshError("load: PLY file must start with 'ply' and have 'end_header'")
    header = data[:end].decode("ascii", errors="replace").splitlines()
    body_start = data.index(b"\n", end) + 1
    fmt = None
    elements: list[tuple[str, int, list[tuple]]] = []
    for line in header:
        tok = line.split()
        if not tok:
            continue
        if tok[0] == "format":
            fmt = tok[1]
        elif tok[0] == "element":
            elements.append((tok[1], int(tok[2]), []))
        elif tok[0] == "property":
            if tok[1] == "list":
                elements[-1][2].append(("list", tok[4], _PLY_TYPES[tok[2]], _PLY_TYPES[tok[3]]))
            else:
                elements[-1][2].append(("scalar", tok[2], _PLY_TYPES[tok[1]]))
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise MeshError(f"load: unsupported PLY format {fmt!r}")
    if fmt == "ascii":
        return _read_ply_ascii(data[body_start:], elements)
    order = "<" if fmt == "binary_little_endian" else ">"
    return _read_ply_binary(data, body_start, elements, order)


def _ply_vertex_columns(props: list[tuple]) -> list[int]:
    names = [p[1] for p in props]
    try:
        return [names.index(a) for a in ("x", "y", "z")]
    except ValueError:
        raise MeshError("load: PLY vertex element lacks x, y, z properties") from None


def _read_ply_ascii(body: bytes, elements) -> tuple[np.ndarray, np.ndarray]:
    lines = body.decode("ascii", errors="replace").split("\n")
    at = 0
    vertices = np.zeros((0, 3))
    polys: list[list[int]] = []
    for name, count, props in elements:
        rows = [ln.split() for ln in lines[at : at + count]]
        at += count
        if name == "vertex":
            cols = _ply_vertex_columns(props)
            vertices = np.array([[r[c] for c in cols] for r in rows], dtype=np.float64).reshape(-1, 3)
        elif name == "face":
            polys = [[int(x) for x in r[1 : 1 + int(r[0])]] for r in rows]
    return vertices, _triangulate(polys)


def _read_ply_binary(data: bytes, offset: int, elements, order: str) -> tuple[np.ndarray, np.ndarray]:
    vertices = np.zeros((0, 3))
    faces = np.zeros((0, 3), np.int64)
    for name, count, props in elements:
        if all(p[0] == "scalar" for p in props):
            dtype = np.dtype([(p[1], order + p[2]) for p in props])
            block = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            offset += dtype.itemsize * count
            if name == "vertex":
                _ply_vertex_columns(props)
                vertices = np.stack([block[a].astype(np.float64) for a in ("x", "y", "z")], 1)
            continue
        if name != "face" or len(props) != 1:
            raise MeshError(f"load: PLY element {name!r} with list properties is not supported")
        _, _, count_type, index_type = props[0]
        # Fast path: every face is a triangle, so records have a fixed size.
        tri = np.dtype([("n", order + count_type), ("i", order + index_type, 3)])
        if offset + tri.itemsize * count <= len(data):
            block = np.frombuffer(data, dtype=tri, count=count, offset=offset)
            if np.all(block["n"] == 3):
                faces = block["i"].astype(np.int64)
                offset += tri.itemsize * count
                continue
        polys = []
        ct, it = np.dtype(order + count_type), np.dtype(order + index_type)
        for _ in range(count):
            k = int(np.frombuffer(data, ct, 1, offset)[0])
            offset += ct.itemsize
            polys.append(np.frombuffer(data, it, k, offset).astype(np.int64).tolist())
            offset += it.itemsize * k
        faces = _triangulate(polys)
    return vertices, faces


def _read_stl(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    n = int(np.frombuffer(data, "<u4", 1, 80)[0]) if len(data) >= 84 else -1
    if n >= 0 and len(data) == 84 + 50 * n:
        rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
        corners = np.frombuffer(data, rec, n, 84)["v"].reshape(-1, 3).astype(np.float64)
    else:
        text = data.decode("ascii", errors="replace")
        if not text.lstrip().startswith("solid"):
            raise MeshError("load: not a binary STL (size mismatch) nor an ASCII STL ('solid')")
        rows = [ln.split()[1:4] for ln in text.splitlines() if ln.strip().startswith("vertex")]
        corners = np.array(rows, dtype=np.float64).reshape(-1, 3)
    # STL stores triangle corners separately: merge identical positions into shared vertices.
    vertices, inverse = np.unique(corners, axis=0, return_inverse=True)
    return vertices, inverse.reshape(-1, 3).astype(np.int64)


def _read_meshio(path: FilePath) -> tuple[np.ndarray, np.ndarray]:
    try:
        import meshio
    except ImportError:
        raise MeshError(
            f"load: {path.suffix!r} files need meshio (pip install 'geodesia[io]'); built in: {', '.join(_NATIVE)}"
        ) from None
    try:
        m = meshio.read(path)
    except Exception as exc:
        raise MeshError(f"load: meshio cannot read {str(path)!r}: {exc}") from None
    tris = [c.data for c in m.cells if c.type == "triangle"]
    polys = [c.data for c in m.cells if c.type in ("quad", "polygon")]
    parts = tris + [_triangulate(np.asarray(p).tolist()) for p in polys]
    if not parts:
        raise MeshError(f"load: {str(path)!r} has no triangles or polygons (cells: {[c.type for c in m.cells]})")
    return np.asarray(m.points, dtype=np.float64), np.concatenate(parts).astype(np.int64)


# ---------------------------------------------------------------------------------- writing
def _as_fields(mesh: TriangleMesh, vertex_data: Mapping[str, Any] | None) -> dict[str, np.ndarray]:
    fields = {}
    for name, values in (vertex_data or {}).items():
        if not str(name).isidentifier():
            raise InputError(f"save: vertex_data name {name!r} must be an identifier")
        a = np.asarray(values, dtype=np.float64)
        if a.shape != (mesh.n_vertices,):
            raise InputError(f"save: vertex_data[{name!r}] must have shape ({mesh.n_vertices},); got {a.shape}")
        fields[str(name)] = a
    return fields


def save(path: str | os.PathLike, mesh: TriangleMesh, vertex_data: Mapping[str, Any] | None = None) -> None:
    """Write ``mesh`` with optional per-vertex scalar fields.

    ``.ply`` (binary, fields as vertex properties) and ``.vtk`` (legacy, fields as point data)
    keep the fields; ``.obj``, ``.off`` and ``.stl`` hold geometry only (fields given there raise).
    Other extensions go to meshio. ``inf`` is written as is (ParaView shows it as out of range).
    """
    p = FilePath(path)
    ext = p.suffix.lower()
    fields = _as_fields(mesh, vertex_data)
    if fields and ext in (".obj", ".off", ".stl"):
        raise InputError(f"save: {ext} files cannot hold vertex_data; use .ply or .vtk (or save_field)")
    v, f = mesh.vertices, mesh.faces
    if ext == ".ply":
        _write_ply(p, v, f, fields)
    elif ext == ".vtk":
        _write_vtk(p, v, f, fields)
    elif ext == ".obj":
        with open(p, "w") as fh:
            np.savetxt(fh, v, fmt="v %.17g %.17g %.17g")
            np.savetxt(fh, f + 1, fmt="f %d %d %d")
    elif ext == ".off":
        with open(p, "w") as fh:
            fh.write(f"OFF\n{len(v)} {len(f)} 0\n")
            np.savetxt(fh, v, fmt="%.17g %.17g %.17g")
            np.savetxt(fh, f, fmt="3 %d %d %d")
    elif ext == ".stl":
        _write_stl(p, mesh)
    else:
        try:
            import meshio
        except ImportError:
            raise InputError(f"save: {ext!r} needs meshio (pip install 'geodesia[io]')") from None
        try:
            meshio.write(p, meshio.Mesh(v, [("triangle", f)], point_data=fields))
        except Exception as exc:
            raise InputError(f"save: meshio cannot write {str(p)!r}: {exc}") from None


def _write_ply(path: FilePath, v: np.ndarray, f: np.ndarray, fields: dict[str, np.ndarray]) -> None:
    props = "".join(f"property double {name}\n" for name in fields)
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment written by geodesia\n"
        f"element vertex {len(v)}\nproperty double x\nproperty double y\nproperty double z\n{props}"
        f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    vdt = np.dtype([("p", "<f8", 3)] + [(name, "<f8") for name in fields])
    vert = np.empty(len(v), vdt)
    vert["p"] = v
    for name, a in fields.items():
        vert[name] = a
    fdt = np.dtype([("n", "u1"), ("i", "<i4", 3)])
    face = np.empty(len(f), fdt)
    face["n"] = 3
    face["i"] = f
    with open(path, "wb") as fh:
        fh.write(header.encode("ascii"))
        fh.write(vert.tobytes())
        fh.write(face.tobytes())


def _write_vtk(path: FilePath, v: np.ndarray, f: np.ndarray, fields: dict[str, np.ndarray]) -> None:
    with open(path, "w") as fh:
        # UNSTRUCTURED_GRID rather than POLYDATA: ParaView reads both, meshio only this one.
        fh.write("# vtk DataFile Version 3.0\nwritten by geodesia\nASCII\nDATASET UNSTRUCTURED_GRID\n")
        fh.write(f"POINTS {len(v)} double\n")
        np.savetxt(fh, v, fmt="%.17g")
        fh.write(f"CELLS {len(f)} {4 * len(f)}\n")
        np.savetxt(fh, np.hstack([np.full((len(f), 1), 3), f]), fmt="%d")
        fh.write(f"CELL_TYPES {len(f)}\n")
        np.savetxt(fh, np.full(len(f), 5), fmt="%d")  # 5 = VTK_TRIANGLE
        if fields:
            fh.write(f"POINT_DATA {len(v)}\n")
            for name, a in fields.items():
                fh.write(f"SCALARS {name} double 1\nLOOKUP_TABLE default\n")
                np.savetxt(fh, a, fmt="%.17g")


def _write_stl(path: FilePath, mesh: TriangleMesh) -> None:
    rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    out = np.zeros(mesh.n_faces, rec)
    out["normal"] = mesh.face_normals
    out["v"] = mesh.vertices[mesh.faces]
    with open(path, "wb") as fh:
        fh.write(b"geodesia".ljust(80, b" "))
        fh.write(np.uint32(mesh.n_faces).tobytes())
        fh.write(out.tobytes())


def save_field(path: str | os.PathLike, values: Any) -> None:
    """Save a per-vertex field as .npy (binary), .txt or .csv (one value per line)."""
    p = FilePath(path)
    a = np.asarray(values, dtype=np.float64)
    ext = p.suffix.lower()
    if ext == ".npy":
        np.save(p, a)
    elif ext in (".txt", ".csv"):
        np.savetxt(p, a, fmt="%.17g")
    else:
        raise InputError(f"save_field: unknown field format {ext!r}; use .npy, .txt or .csv")

