"""TriangleMesh: a validated, immutable triangle mesh with cached connectivity and geometry.

Connectivity (edges, incidences, boundary, manifoldness, components) is built once in C++ by
sorting half-edge keys, O(m log m); geometry is vectorised numpy on top of it.
"""

from __future__ import annotations

import enum
import warnings
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp

from . import _core
from .errors import GeodesiaWarning, InputError, MeshError

if TYPE_CHECKING:
    from ._locality import LocalOrder

__all__ = ["TriangleMesh", "VertexType"]

# Indices are int32 in the core; a face count above this would overflow 3 * n_faces.
_MAX_ELEMENTS = (2**31 - 1) // 3


class VertexType(enum.IntEnum):
    """Polthier–Schmies classification of a vertex by its total angle θ.

    Interior vertices compare θ with 2π, boundary vertices with π: Euclidean (equal, the
    neighbourhood unfolds flat), spherical (less, positive curvature: no geodesic passes through),
    hyperbolic (more, negative curvature: many geodesics pass through).
    """

    UNREFERENCED = -1
    EUCLIDEAN = 0
    SPHERICAL = 1
    HYPERBOLIC = 2


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _as_vertices(vertices: Any) -> np.ndarray:
    try:
        v = np.asarray(vertices)
    except Exception as exc:  # ragged lists and the like
        raise MeshError(f"TriangleMesh: vertices cannot be read as an array ({exc})") from None
    if v.dtype == bool or not (np.issubdtype(v.dtype, np.integer) or np.issubdtype(v.dtype, np.floating)):
        raise MeshError(f"TriangleMesh: vertices must be real numbers; got dtype {v.dtype}")
    if v.ndim != 2 or v.shape[1] not in (2, 3):
        raise MeshError(f"TriangleMesh: vertices must have shape (n, 3) or (n, 2); got {v.shape}")
    if v.shape[0] == 0:
        raise MeshError("TriangleMesh: the mesh is empty (no vertices)")
    if v.shape[0] > _MAX_ELEMENTS:
        raise MeshError(f"TriangleMesh: {v.shape[0]} vertices exceed the limit of {_MAX_ELEMENTS}")
    v = np.array(v, dtype=np.float64, order="C")
    if v.shape[1] == 2:  # planar meshes: embed in z = 0
        v = np.hstack([v, np.zeros((v.shape[0], 1))])
    bad = ~np.isfinite(v)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise MeshError(f"TriangleMesh: vertices[{i}, {j}]={v[i, j]} is not finite")
    huge = np.abs(v) > 1e150  # squared lengths and areas would overflow to inf
    if huge.any():
        i, j = np.argwhere(huge)[0]
        raise MeshError(f"TriangleMesh: vertices[{i}, {j}]={v[i, j]} is too large (|x| must be <= 1e150)")
    return _readonly(v)


def _as_faces(faces: Any, n_vertices: int) -> np.ndarray:
    try:
        f = np.asarray(faces)
    except Exception as exc:
        raise MeshError(f"TriangleMesh: faces cannot be read as an array ({exc})") from None
    if f.ndim != 2 or f.shape[1] != 3:
        raise MeshError(f"TriangleMesh: faces must have shape (m, 3); got {f.shape}")
    if f.shape[0] == 0:
        raise MeshError("TriangleMesh: the mesh is empty (no faces)")
    if f.dtype == bool or not np.issubdtype(f.dtype, np.integer):
        raise MeshError(f"TriangleMesh: faces must hold integer vertex indices; got dtype {f.dtype}")
    if f.shape[0] > _MAX_ELEMENTS:
        raise MeshError(f"TriangleMesh: {f.shape[0]} faces exceed the limit of {_MAX_ELEMENTS}")
    if f.dtype == np.uint64 and f.max() > np.iinfo(np.int64).max:
        i, j = np.unravel_index(int(np.argmax(f)), f.shape)
        raise MeshError(f"TriangleMesh: faces[{i}, {j}]={f[i, j]} is out of range for {n_vertices} vertices")
    f = np.array(f, dtype=np.int64, order="C")
    bad = (f < 0) | (f >= n_vertices)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise MeshError(
            f"TriangleMesh: faces[{i}, {j}]={f[i, j]} is out of range for a mesh with {n_vertices} vertices"
        )
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    if repeated.any():
        i = int(np.argmax(repeated))
        raise MeshError(f"TriangleMesh: face {i} repeats a vertex; got {f[i].tolist()}")
    return _readonly(f)


class TriangleMesh:
    """A triangle mesh, validated once and immutable.

    Parameters
    ----------
    vertices : array_like, shape (n, 3) or (n, 2)
        Vertex positions (planar input is embedded at z = 0).
    faces : array_like of int, shape (m, 3)
        Vertex indices of each triangle.
    degenerate_tolerance : float
        A face is degenerate (zero-area) when its area is at most this times the squared bounding-box
        diagonal. Degenerate faces are allowed with a `GeodesiaWarning`; methods that cannot cope
        refuse them.

    Raises
    ------
    MeshError
        Wrong shape or dtype, empty mesh, NaN/inf coordinates, an index out of range, a face that
        repeats a vertex, duplicate faces. Non-manifold elements, inconsistent orientation and
        unreferenced vertices are allowed and reported (`is_manifold`, `nonmanifold_edges`, ...).

    Notes
    -----
    Connectivity is built in C++ in O(m log m). Every array attribute is read-only.

    Examples
    --------
    >>> import geodesia as gd
    >>> mesh = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> mesh.n_vertices, mesh.n_faces, mesh.n_edges, mesh.is_closed
    (3, 1, 3, False)
    """

    def __init__(self, vertices: Any, faces: Any, *, degenerate_tolerance: float = 1e-14):
        self._vertices = _as_vertices(vertices)
        self._faces = _as_faces(faces, self._vertices.shape[0])
        self._connectivity = _core.MeshConnectivity(self._faces, self._vertices.shape[0])
        duplicates = self._connectivity.duplicate_faces
        if len(duplicates):
            a, b = (int(x) for x in duplicates[0])
            raise MeshError(
                f"TriangleMesh: faces {a} and {b} are duplicates (vertices {sorted(self._faces[a].tolist())})"
            )
        self._degenerate_tolerance = float(degenerate_tolerance)
        n_degenerate = len(self.degenerate_faces)
        if n_degenerate:
            warnings.warn(
                f"TriangleMesh: {n_degenerate} zero-area face(s), first face {int(self.degenerate_faces[0])}",
                GeodesiaWarning,
                stacklevel=2,
            )

    # ------------------------------------------------------------------ construction helpers
    @classmethod
    def _renumbered(cls, vertices: np.ndarray, faces: np.ndarray, degenerate_tolerance: float,
                    degenerate_faces: np.ndarray) -> "TriangleMesh":
        """A renumbering of a valid mesh (`LocalOrder.inner`): no checks, no warnings again."""
        self = object.__new__(cls)
        self._vertices = _readonly(np.ascontiguousarray(vertices, dtype=np.float64))
        self._faces = _readonly(np.ascontiguousarray(faces, dtype=np.int64))
        self._connectivity = _core.MeshConnectivity(self._faces, self._vertices.shape[0])
        self._degenerate_tolerance = float(degenerate_tolerance)
        self.__dict__["degenerate_faces"] = _readonly(np.asarray(degenerate_faces, dtype=np.int64))
        return self

    @classmethod
    def from_any(cls, obj: Any) -> "TriangleMesh":
        """Build a mesh from a trimesh, meshio, pyvista or open3d mesh, or a ``(V, F)`` pair."""
        if isinstance(obj, TriangleMesh):
            return obj
        if isinstance(obj, (tuple, list)) and len(obj) == 2:
            return cls(obj[0], obj[1])
        if hasattr(obj, "cells_dict") and hasattr(obj, "points"):  # meshio
            cells = obj.cells_dict
            if "triangle" not in cells:
                raise MeshError(f"TriangleMesh.from_any: meshio mesh has no triangles (cells: {list(cells)})")
            return cls(obj.points, cells["triangle"])
        if hasattr(obj, "faces") and hasattr(obj, "vertices"):  # trimesh (its .triangles are coordinates)
            return cls(np.asarray(obj.vertices), np.asarray(obj.faces))
        if hasattr(obj, "triangles") and hasattr(obj, "vertices"):  # open3d
            return cls(np.asarray(obj.vertices), np.asarray(obj.triangles))
        if hasattr(obj, "points") and hasattr(obj, "faces") and hasattr(obj, "is_all_triangles"):  # pyvista
            flat = np.asarray(obj.faces)
            if not obj.is_all_triangles:
                raise MeshError("TriangleMesh.from_any: pyvista mesh is not all triangles (call .triangulate())")
            return cls(np.asarray(obj.points), flat.reshape(-1, 4)[:, 1:])
        raise MeshError(f"TriangleMesh.from_any: cannot read a mesh from {type(obj).__name__}")

    def _fields(self, fields: Any) -> dict:
        out = {}
        for name, value in (fields or {}).items():
            a = np.asarray(value)
            if a.shape[:1] != (self.n_vertices,):
                raise InputError(f"TriangleMesh: field {name!r} must have one value per vertex; got shape {a.shape}")
            out[str(name)] = a
        return out

    def to_trimesh(self, fields: Any = None):
        """A ``trimesh.Trimesh`` (vertex order kept; ``fields``: name -> per-vertex array as
        vertex attributes)."""
        try:
            import trimesh
        except ImportError:
            raise InputError("to_trimesh needs trimesh (pip install 'geodesia[io]')") from None
        m = trimesh.Trimesh(self.vertices.copy(), self.faces.copy(), process=False)
        for name, a in self._fields(fields).items():
            m.vertex_attributes[name] = a
        return m

    def to_meshio(self, fields: Any = None):
        """A ``meshio.Mesh`` with ``fields`` as point data."""
        try:
            import meshio
        except ImportError:
            raise InputError("to_meshio needs meshio (pip install 'geodesia[io]')") from None
        return meshio.Mesh(self.vertices.copy(), [("triangle", self.faces.copy())], point_data=self._fields(fields))

    def to_pyvista(self, fields: Any = None):
        """A ``pyvista.PolyData`` with ``fields`` as point data."""
        try:
            import pyvista
        except ImportError:
            raise InputError("to_pyvista needs pyvista (pip install pyvista)") from None
        cells = np.hstack([np.full((self.n_faces, 1), 3), self.faces]).ravel()
        m = pyvista.PolyData(self.vertices.copy(), cells)
        for name, a in self._fields(fields).items():
            m.point_data[name] = a
        return m

    def __repr__(self) -> str:
        return (
            f"TriangleMesh(n_vertices={self.n_vertices}, n_faces={self.n_faces}, n_edges={self.n_edges}, "
            f"components={self.n_components}, closed={self.is_closed}, manifold={self.is_manifold})"
        )

    # ------------------------------------------------------------------ basic data
    @property
    def vertices(self) -> np.ndarray:
        """(n, 3) float64 vertex positions (read-only)."""
        return self._vertices

    @property
    def faces(self) -> np.ndarray:
        """(m, 3) int64 vertex indices (read-only)."""
        return self._faces

    @property
    def n_vertices(self) -> int:
        return int(self._vertices.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self._faces.shape[0])

    @property
    def n_edges(self) -> int:
        return int(self._connectivity.n_edges)

    @property
    def connectivity(self) -> "_core.MeshConnectivity":
        """The C++ connectivity shared by every solver (private API)."""
        return self._connectivity

    @cached_property
    def _local_order(self) -> "LocalOrder":
        """This mesh renumbered for cache locality: the front solvers' working copy (private API)."""
        from ._locality import LocalOrder  # noqa: PLC0415 - built on first use

        return LocalOrder(self)

    # ------------------------------------------------------------------ connectivity
    @property
    def edges(self) -> np.ndarray:
        """(E, 2) int32 undirected edges ``(a, b)`` with ``a < b``, sorted."""
        return self._connectivity.edges

    @property
    def face_edges(self) -> np.ndarray:
        """(m, 3) int32: ``face_edges[f, i]`` joins ``faces[f, i]`` and ``faces[f, (i + 1) % 3]``."""
        return self._connectivity.face_edges

    @cached_property
    def edge_faces(self) -> np.ndarray:
        """(E, 2) int64 faces on each side of an edge; -1 where there is none (boundary).

        For a non-manifold edge the two lowest face indices are given (see `edge_face_lists`).
        """
        c = self._connectivity
        offsets = np.asarray(c.edge_face_offsets, dtype=np.int64)
        faces = np.asarray(c.edge_faces, dtype=np.int64)
        out = np.full((self.n_edges, 2), -1, dtype=np.int64)
        out[:, 0] = faces[offsets[:-1]]
        has_two = np.diff(offsets) >= 2
        out[has_two, 1] = faces[offsets[:-1][has_two] + 1]
        return _readonly(out)

    @cached_property
    def edge_face_counts(self) -> np.ndarray:
        """(E,) number of faces on each edge (1 boundary, 2 interior, more: non-manifold)."""
        return _readonly(np.diff(np.asarray(self._connectivity.edge_face_offsets)).astype(np.int64))

    @property
    def boundary_edges(self) -> np.ndarray:
        """Indices of edges with exactly one face."""
        return self._connectivity.boundary_edges

    @cached_property
    def boundary_loops(self) -> list[np.ndarray]:
        """Boundary loops (components of the boundary-edge graph), each as a walk of vertex indices."""
        c = self._connectivity
        offsets = c.boundary_loop_offsets
        verts = c.boundary_loop_vertices
        return [verts[offsets[i] : offsets[i + 1]] for i in range(len(offsets) - 1)]

    @cached_property
    def is_boundary_vertex(self) -> np.ndarray:
        """(n,) bool: vertex lies on a boundary edge."""
        out = np.zeros(self.n_vertices, dtype=bool)
        out[self.edges[self.boundary_edges].ravel()] = True
        return _readonly(out)

    @property
    def nonmanifold_edges(self) -> np.ndarray:
        """Indices of edges with three or more faces."""
        return self._connectivity.nonmanifold_edges

    @property
    def nonmanifold_vertices(self) -> np.ndarray:
        """Vertices whose faces form more than one edge-connected fan (e.g. bow-ties)."""
        return self._connectivity.nonmanifold_vertices

    @property
    def inconsistent_edges(self) -> np.ndarray:
        """Two-face edges whose faces are oriented inconsistently (both traverse it the same way)."""
        return self._connectivity.inconsistent_edges

    @property
    def unreferenced_vertices(self) -> np.ndarray:
        """Vertices used by no face (allowed; their distance is always inf)."""
        return self._connectivity.unreferenced_vertices

    @property
    def is_closed(self) -> bool:
        return len(self.boundary_edges) == 0

    @property
    def is_edge_manifold(self) -> bool:
        return len(self.nonmanifold_edges) == 0

    @property
    def is_vertex_manifold(self) -> bool:
        return len(self.nonmanifold_vertices) == 0

    @property
    def is_manifold(self) -> bool:
        """Edge- and vertex-manifold."""
        return self.is_edge_manifold and self.is_vertex_manifold

    @cached_property
    def is_consistently_oriented(self) -> bool:
        return len(self.inconsistent_edges) == 0

    @property
    def n_components(self) -> int:
        """Number of connected components (through shared vertices; unreferenced vertices excluded)."""
        return int(self._connectivity.n_components)

    @property
    def vertex_components(self) -> np.ndarray:
        """(n,) component label of each vertex; -1 for unreferenced vertices."""
        return self._connectivity.vertex_component

    @property
    def face_components(self) -> np.ndarray:
        """(m,) component label of each face."""
        return self._connectivity.face_component

    @cached_property
    def components(self) -> list[np.ndarray]:
        """Vertex indices of each connected component."""
        labels = np.asarray(self.vertex_components)
        order = np.argsort(labels, kind="stable")
        counts = np.bincount(labels[labels >= 0], minlength=self.n_components)
        start = int(np.sum(labels < 0))
        bounds = start + np.concatenate([[0], np.cumsum(counts)])
        return [_readonly(order[bounds[i] : bounds[i + 1]]) for i in range(self.n_components)]

    @cached_property
    def euler_characteristic(self) -> int:
        """V - E + F over referenced vertices."""
        n_used = self.n_vertices - len(self.unreferenced_vertices)
        return int(n_used - self.n_edges + self.n_faces)

    @cached_property
    def genus(self) -> int | None:
        """Total genus summed over components (χ_c = 2 - 2g_c - b_c); None unless manifold and oriented."""
        if not (self.is_manifold and self.is_consistently_oriented):
            return None
        labels = np.asarray(self.vertex_components)
        k = self.n_components
        v = np.bincount(labels[labels >= 0], minlength=k)
        f = np.bincount(np.asarray(self.face_components), minlength=k)
        edge_comp = labels[self.edges[:, 0]]
        e = np.bincount(edge_comp, minlength=k)
        b = np.zeros(k, dtype=np.int64)
        for loop in self.boundary_loops:
            b[labels[loop[0]]] += 1
        chi = v - e + f
        return int(np.sum((2 - chi - b) // 2))

    # ------------------------------------------------------------------ sparse adjacency
    def vertex_neighbors(self, v: int) -> np.ndarray:
        """Neighbouring vertices of vertex ``v``, increasing."""
        c = self._connectivity
        v = self._check_vertex(v, "vertex_neighbors")
        return c.vertex_neighbors[c.vertex_offsets[v] : c.vertex_offsets[v + 1]]

    def vertex_faces(self, v: int) -> np.ndarray:
        """Faces incident to vertex ``v``, increasing."""
        c = self._connectivity
        v = self._check_vertex(v, "vertex_faces")
        return c.vertex_faces[c.vertex_face_offsets[v] : c.vertex_face_offsets[v + 1]]

    def _check_vertex(self, v: Any, where: str) -> int:
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            raise MeshError(f"{where}: vertex must be an integer; got {v!r}")
        if not 0 <= int(v) < self.n_vertices:
            raise MeshError(f"{where}: vertex {v} is out of range for a mesh with {self.n_vertices} vertices")
        return int(v)

    @cached_property
    def adjacency_matrix(self) -> sp.csr_matrix:
        """Symmetric (n, n) CSR matrix of edge lengths."""
        c = self._connectivity
        n = self.n_vertices
        return sp.csr_matrix(
            (self.edge_lengths[c.vertex_neighbor_edges], c.vertex_neighbors, c.vertex_offsets), shape=(n, n)
        )

    # ------------------------------------------------------------------ geometry
    @cached_property
    def edge_lengths(self) -> np.ndarray:
        """(E,) Euclidean edge lengths."""
        e = self.edges
        return _readonly(np.linalg.norm(self._vertices[e[:, 1]] - self._vertices[e[:, 0]], axis=1))

    @cached_property
    def mean_edge_length(self) -> float:
        return float(self.edge_lengths.mean())

    @cached_property
    def bounding_box(self) -> np.ndarray:
        """(2, 3) min and max corners over referenced vertices."""
        used = np.ones(self.n_vertices, dtype=bool)
        used[self.unreferenced_vertices] = False
        v = self._vertices[used] if len(self.unreferenced_vertices) else self._vertices
        return _readonly(np.stack([v.min(axis=0), v.max(axis=0)]))

    @cached_property
    def diagonal(self) -> float:
        """Length of the bounding-box diagonal."""
        lo, hi = self.bounding_box
        return float(np.linalg.norm(hi - lo))

    @cached_property
    def _face_cross(self) -> np.ndarray:
        v, f = self._vertices, self._faces
        p0 = v[f[:, 0]]
        a, b = v[f[:, 1]] - p0, v[f[:, 2]] - p0
        # Written out: several times faster than np.cross on large arrays.
        return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                         a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                         a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)

    @cached_property
    def face_areas(self) -> np.ndarray:
        """(m,) triangle areas."""
        return _readonly(0.5 * np.linalg.norm(self._face_cross, axis=1))

    @cached_property
    def degenerate_faces(self) -> np.ndarray:
        """Faces whose area is at most ``degenerate_tolerance * diagonal**2``."""
        limit = self._degenerate_tolerance * self.diagonal**2
        return _readonly(np.flatnonzero(self.face_areas <= limit))

    @cached_property
    def face_normals(self) -> np.ndarray:
        """(m, 3) unit normals (zero for degenerate faces)."""
        n = self._face_cross
        norm = np.linalg.norm(n, axis=1, keepdims=True)
        return _readonly(np.divide(n, norm, out=np.zeros_like(n), where=norm > 0))

    @cached_property
    def corner_angles(self) -> np.ndarray:
        """(m, 3) interior angle at each corner ``faces[f, i]`` (atan2 form: accurate for slivers)."""
        v, f = self._vertices, self._faces
        out = np.empty(f.shape, dtype=np.float64)
        for i in range(3):
            a = v[f[:, (i + 1) % 3]] - v[f[:, i]]
            b = v[f[:, (i + 2) % 3]] - v[f[:, i]]
            out[:, i] = np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))
        return _readonly(out)

    @cached_property
    def vertex_angle_sums(self) -> np.ndarray:
        """(n,) total angle θ(v) around each vertex (0 for unreferenced vertices)."""
        return _readonly(
            np.bincount(self._faces.ravel(), weights=self.corner_angles.ravel(), minlength=self.n_vertices)
        )

    @cached_property
    def angle_defects(self) -> np.ndarray:
        """(n,) discrete Gaussian curvature: 2π - θ inside, π - θ on the boundary (0 if unreferenced).

        Sums to 2π·χ (discrete Gauss–Bonnet).
        """
        full = np.where(self.is_boundary_vertex, np.pi, 2 * np.pi)
        out = full - self.vertex_angle_sums
        out[self.unreferenced_vertices] = 0.0
        return _readonly(out)

    def vertex_types(self, tolerance: float = 1e-9) -> np.ndarray:
        """(n,) `VertexType` codes by comparing the angle defect with ``tolerance`` radians.

        Polthier & Schmies, "Straightest geodesics on polyhedral surfaces" (1998).
        """
        k = self.angle_defects
        out = np.where(k > tolerance, VertexType.SPHERICAL, np.where(k < -tolerance, VertexType.HYPERBOLIC, 0))
        out = out.astype(np.int8)
        out[self.unreferenced_vertices] = VertexType.UNREFERENCED
        return _readonly(out)

    @cached_property
    def vertex_normals(self) -> np.ndarray:
        """(n, 3) angle-weighted unit vertex normals (zero for unreferenced vertices)."""
        w = self.corner_angles
        out = np.zeros((self.n_vertices, 3))
        for i in range(3):
            np.add.at(out, self._faces[:, i], self.face_normals * w[:, i : i + 1])
        norm = np.linalg.norm(out, axis=1, keepdims=True)
        return _readonly(np.divide(out, norm, out=np.zeros_like(out), where=norm > 0))

    # ------------------------------------------------------------------ refinement
    def subdivided(self, levels: int = 1) -> "TriangleMesh":
        """Split every face into 4 at its edge midpoints, ``levels`` times (the surface is unchanged).

        Vertex ``v`` keeps index ``v``; the midpoint of edge ``e`` of this mesh gets index
        ``n_vertices + e``. Works on any mesh (non-manifold edges get one midpoint).
        """
        if isinstance(levels, bool) or not isinstance(levels, (int, np.integer)) or levels < 0:
            raise MeshError(f"subdivided: levels must be an integer >= 0; got {levels!r}")
        mesh = self
        for _ in range(int(levels)):
            n, e = mesh.n_vertices, np.asarray(mesh.edges)
            vertices = np.vstack([mesh.vertices, 0.5 * (mesh.vertices[e[:, 0]] + mesh.vertices[e[:, 1]])])
            f, m = mesh.faces, n + np.asarray(mesh.face_edges, dtype=np.int64)  # m[:, i]: midpoint of side i
            faces = np.concatenate([
                np.stack([f[:, 0], m[:, 0], m[:, 2]], 1), np.stack([f[:, 1], m[:, 1], m[:, 0]], 1),
                np.stack([f[:, 2], m[:, 2], m[:, 1]], 1), np.stack([m[:, 0], m[:, 1], m[:, 2]], 1)])
            with warnings.catch_warnings():  # degenerate faces were already reported for this mesh
                warnings.simplefilter("ignore", GeodesiaWarning)
                mesh = TriangleMesh(vertices, faces, degenerate_tolerance=self._degenerate_tolerance)
        return mesh

    # ------------------------------------------------------------------ requirements of methods
    def require_manifold(self, where: str) -> None:
        """Raise `MeshError` naming the first non-manifold edge or vertex."""
        if len(self.nonmanifold_edges):
            e = int(self.nonmanifold_edges[0])
            a, b = self.edges[e]
            raise MeshError(
                f"{where}: needs a manifold mesh; edge {e} ({a}, {b}) has {self.edge_face_counts[e]} faces "
                f"({len(self.nonmanifold_edges)} non-manifold edges in all)"
            )
        if len(self.nonmanifold_vertices):
            v = int(self.nonmanifold_vertices[0])
            raise MeshError(
                f"{where}: needs a manifold mesh; vertex {v} joins several fans of faces "
                f"({len(self.nonmanifold_vertices)} non-manifold vertices in all)"
            )

    def require_positive_edges(self, where: str) -> None:
        """Raise `MeshError` naming the first edge of zero length (coincident vertices, or
        coordinates so small that lengths underflow)."""
        zero = np.flatnonzero(~(np.asarray(self.edge_lengths) > 0))
        if len(zero):
            e = int(zero[0])
            a, b = self.edges[e]
            raise MeshError(f"{where}: edge {e} ({a}, {b}) has zero length ({len(zero)} such edges); "
                            "merge coincident vertices or rescale the coordinates")

    def require_nondegenerate(self, where: str) -> None:
        """Raise `MeshError` naming the first zero-area face."""
        if len(self.degenerate_faces):
            f = int(self.degenerate_faces[0])
            raise MeshError(
                f"{where}: needs faces of positive area; face {f} {self._faces[f].tolist()} has area "
                f"{self.face_areas[f]:.3g} ({len(self.degenerate_faces)} degenerate faces in all)"
            )

    # ------------------------------------------------------------------ shared solver state
    @cached_property
    def edge_graph(self) -> "_core.EdgeGraph":
        """The C++ edge graph weighted by edge lengths (private API, shared by solvers)."""
        return _core.EdgeGraph(self._connectivity, np.ascontiguousarray(self.edge_lengths))
