"""Points on a mesh surface, and the one normaliser every method uses for sources and targets.

A source or target is a vertex index, a sequence of them, a `SurfacePoint(face, barycentric)`, a
`SurfacePoints` batch, or a list mixing these. Everything is normalised to a `PointSet`: per point,
either a vertex index or a (face, barycentric) pair.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterable

import numpy as np

from .errors import InputError

if TYPE_CHECKING:
    from .mesh import TriangleMesh

__all__ = ["SurfacePoint", "SurfacePoints", "PointSet", "as_points"]

_BARY_NEGATIVE_TOL = 1e-12
_BARY_SUM_TOL = 1e-9
_VERTEX_SNAP_TOL = 1e-12


@dataclass(frozen=True)
class SurfacePoint:
    """A point inside face ``face`` with barycentric coordinates ``barycentric`` (3 numbers, sum 1)."""

    face: int
    barycentric: tuple[float, float, float]

    def __init__(self, face: int, barycentric: Iterable[float]):
        object.__setattr__(self, "face", face)
        object.__setattr__(self, "barycentric", tuple(float(x) for x in np.asarray(barycentric, dtype=float).ravel()))

    @classmethod
    def _trusted(cls, face: int, barycentric: tuple) -> "SurfacePoint":
        """From the core's output, without conversions."""
        self = object.__new__(cls)
        object.__setattr__(self, "face", face)
        object.__setattr__(self, "barycentric", barycentric)
        return self

    def position(self, mesh: "TriangleMesh") -> np.ndarray:
        pts = as_points(mesh, self, "SurfacePoint.position")
        return pts.positions(mesh)[0]


@dataclass(frozen=True, eq=False)
class SurfacePoints:
    """A batch of surface points: ``faces`` (k,) and ``barycentric`` (k, 3)."""

    faces: np.ndarray
    barycentric: np.ndarray

    def __init__(self, faces: Any, barycentric: Any):
        f = np.array(faces, dtype=np.int64, copy=True).reshape(-1)
        b = np.array(barycentric, dtype=np.float64, copy=True).reshape(-1, 3) if np.size(barycentric) else np.zeros((0, 3))
        if len(f) != len(b):
            raise InputError(f"SurfacePoints: {len(f)} faces but {len(b)} barycentric rows")
        f.flags.writeable = False
        b.flags.writeable = False
        object.__setattr__(self, "faces", f)
        object.__setattr__(self, "barycentric", b)

    @classmethod
    def _trusted(cls, faces: np.ndarray, barycentric: np.ndarray) -> "SurfacePoints":
        """Wrap fresh int64 (k,) / float64 (k, 3) arrays from the core without copying or checks."""
        self = object.__new__(cls)
        faces.flags.writeable = False
        barycentric.flags.writeable = False
        object.__setattr__(self, "faces", faces)
        object.__setattr__(self, "barycentric", barycentric)
        return self

    def __len__(self) -> int:
        return len(self.faces)

    def __getitem__(self, i: int) -> SurfacePoint:
        return SurfacePoint(int(self.faces[i]), self.barycentric[i])

    @classmethod
    def from_vertices(cls, mesh: "TriangleMesh", vertices: Any) -> "SurfacePoints":
        """Each vertex as a corner of its lowest-index incident face (one-hot barycentric)."""
        pts = as_points(mesh, vertices, "SurfacePoints.from_vertices")
        return pts.as_surface_points(mesh)

    def positions(self, mesh: "TriangleMesh") -> np.ndarray:
        return as_points(mesh, self, "SurfacePoints.positions").positions(mesh)


@dataclass(frozen=True, eq=False)
class PointSet:
    """Normalised points: ``vertex[i] >= 0`` for a vertex point, else ``(face[i], bary[i])``."""

    vertex: np.ndarray  # (k,) int64, -1 for face points
    face: np.ndarray  # (k,) int64, -1 for vertex points
    bary: np.ndarray  # (k, 3) float64, zero rows for vertex points

    def __len__(self) -> int:
        return len(self.vertex)

    @property
    def is_vertex(self) -> np.ndarray:
        return self.vertex >= 0

    def positions(self, mesh: "TriangleMesh") -> np.ndarray:
        out = np.empty((len(self), 3))
        v = self.is_vertex
        out[v] = mesh.vertices[self.vertex[v]]
        corners = mesh.vertices[mesh.faces[self.face[~v]]]  # (k, 3, 3)
        out[~v] = np.einsum("kc,kcd->kd", self.bary[~v], corners)
        return out

    def as_surface_points(self, mesh: "TriangleMesh") -> SurfacePoints:
        faces = self.face.copy()
        bary = self.bary.copy()
        offsets = mesh.connectivity.vertex_face_offsets
        for i in np.flatnonzero(self.is_vertex):
            v = self.vertex[i]
            if offsets[v] == offsets[v + 1]:
                raise InputError(f"vertex {v} is unreferenced: it lies on no face")
            f = int(mesh.connectivity.vertex_faces[offsets[v]])
            faces[i] = f
            bary[i] = (mesh.faces[f] == v).astype(float)
        return SurfacePoints(faces, bary)


def _scalar_vertex(x: Any) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def as_points(mesh: "TriangleMesh", points: Any, where: str, name: str = "sources") -> PointSet:
    """Normalise ``points`` for ``mesh``; raise `InputError` naming the offending entry."""
    vertex: list[int] = []
    face: list[int] = []
    bary: list[np.ndarray] = []

    def add_vertex(v: Any, label: str) -> None:
        if not _scalar_vertex(v):
            raise InputError(f"{where}: {label}={v!r} is not an integer vertex index")
        if not 0 <= int(v) < mesh.n_vertices:
            raise InputError(f"{where}: {label}={v} is out of range for a mesh with {mesh.n_vertices} vertices")
        vertex.append(int(v))
        face.append(-1)
        bary.append(np.zeros(3))

    def add_face_points(faces: np.ndarray, b: np.ndarray, label: str) -> None:
        faces = np.asarray(faces, dtype=np.int64)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
        lab = lambda j: label if len(faces) == 1 else f"{label}[{j}]"  # noqa: E731
        bad = (faces < 0) | (faces >= mesh.n_faces)
        if bad.any():
            j = int(np.argmax(bad))
            raise InputError(f"{where}: {lab(j)} face {faces[j]} is out of range for a mesh with {mesh.n_faces} faces")
        bad = ~np.all(np.isfinite(b), axis=1)
        if bad.any():
            j = int(np.argmax(bad))
            raise InputError(f"{where}: {lab(j)} barycentric {b[j].tolist()} is not finite")
        bad = (b.min(axis=1) < -_BARY_NEGATIVE_TOL) | (np.abs(b.sum(axis=1) - 1.0) > _BARY_SUM_TOL)
        if bad.any():
            j = int(np.argmax(bad))
            raise InputError(f"{where}: {lab(j)} barycentric {b[j].tolist()} must be >= 0 and sum to 1 "
                             f"(the point must lie in face {faces[j]})")
        w = np.clip(b, 0.0, None)
        w /= w.sum(axis=1, keepdims=True)
        corner = np.argmax(w, axis=1)
        at_vertex = w[np.arange(len(w)), corner] >= 1.0 - _VERTEX_SNAP_TOL  # exactly at a corner: a vertex
        verts = np.where(at_vertex, mesh.faces[faces, corner] if len(faces) else faces, -1)
        vertex.extend(verts.tolist())
        face.extend(np.where(at_vertex, -1, faces).tolist())
        bary.extend(np.where(at_vertex[:, None], 0.0, w))

    def add(item: Any, label: str) -> None:
        if isinstance(item, SurfacePoint):
            if len(item.barycentric) != 3:
                raise InputError(f"{where}: {label} needs 3 barycentric coordinates; got {len(item.barycentric)}")
            if not _scalar_vertex(item.face):
                raise InputError(f"{where}: {label} face {item.face!r} is not an integer")
            add_face_points(np.array([int(item.face)]), np.array([item.barycentric]), label)
        elif isinstance(item, SurfacePoints):
            add_face_points(item.faces, item.barycentric, label)
        elif _scalar_vertex(item):
            add_vertex(item, label)
        elif isinstance(item, np.ndarray) and item.ndim == 0:
            add(item[()], label)
        else:
            raise InputError(
                f"{where}: {label}={item!r} is not a vertex index, SurfacePoint or SurfacePoints"
            )

    if _scalar_vertex(points):  # the common case, kept cheap
        if not 0 <= points < mesh.n_vertices:
            raise InputError(f"{where}: {name}={points} is out of range for a mesh with {mesh.n_vertices} vertices")
        return _finish(mesh, np.array([points], np.int64), np.array([-1], np.int64), np.zeros((1, 3)), where, name)
    if isinstance(points, (SurfacePoint, SurfacePoints)):
        add(points, name)
    elif isinstance(points, np.ndarray) and points.ndim == 0:
        add(points[()], name)
    elif isinstance(points, np.ndarray) and points.dtype != object:
        if points.dtype == bool or not np.issubdtype(points.dtype, np.integer):
            raise InputError(f"{where}: {name} must be integer vertex indices; got dtype {points.dtype}")
        if points.ndim != 1:
            raise InputError(f"{where}: {name} must be one-dimensional; got shape {points.shape}")
        bad = (points < 0) | (points >= mesh.n_vertices)
        if bad.any():
            i = int(np.argmax(bad))
            raise InputError(
                f"{where}: {name}[{i}]={points[i]} is out of range for a mesh with {mesh.n_vertices} vertices"
            )
        k = len(points)
        return _finish(mesh, points.astype(np.int64), np.full(k, -1, np.int64), np.zeros((k, 3)), where, name)
    elif isinstance(points, (list, tuple, np.ndarray)):
        for i, item in enumerate(points):
            add(item, f"{name}[{i}]")
    else:
        raise InputError(f"{where}: {name}={points!r} is not a vertex index, SurfacePoint or SurfacePoints")
    return _finish(
        mesh,
        np.array(vertex, dtype=np.int64),
        np.array(face, dtype=np.int64),
        np.array(bary, dtype=np.float64).reshape(-1, 3),
        where,
        name,
    )


def _finish(mesh: "TriangleMesh", vertex, face, bary, where: str, name: str) -> PointSet:
    if len(vertex) == 0:
        raise InputError(f"{where}: {name} is empty")
    for a in (vertex, face, bary):
        a.flags.writeable = False
    return PointSet(vertex, face, bary)
