"""A mesh's locality order: the same mesh with its vertices grouped by connected component and
along a Z-order (Morton) curve of their positions within each, and its faces following their
vertices.

Front propagations (windows, fast marching, virtual sources, Dijkstra) touch a vertex's and its
faces' records in the order the front reaches them, which is spatial. On meshes stored in no
spatial order (armadillo: 3 of 4 adjacent faces are more than 1,000 indices apart) every step
is a cache miss; in this order neighbours share cache lines and pages (armadillo: the exact sweep
15–30 % faster, fast marching 33 %). Solvers run on `LocalOrder.inner` and map their inputs and
outputs through it, so users see their own numbering.
"""

from __future__ import annotations

import warnings
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from .errors import GeodesiaWarning
from .points import PointSet

if TYPE_CHECKING:
    from .mesh import TriangleMesh

_MORTON_BITS = 10  # 1024 cells per axis: a few vertices per cell on meshes of a million


def morton_keys(points: np.ndarray, bits: int = _MORTON_BITS) -> np.ndarray:
    """Z-order keys of (n, 3) points quantised to ``2**bits`` cells per axis of their bounding cube."""
    lo = points.min(axis=0)
    extent = float((points.max(axis=0) - lo).max())
    cells = ((points - lo) * ((2**bits - 1) / extent if extent > 0 else 0.0)).astype(np.uint64)
    keys = np.zeros(len(points), np.uint64)
    for b in range(bits):
        for axis in range(3):
            keys |= ((cells[:, axis] >> np.uint64(b)) & np.uint64(1)) << np.uint64(3 * b + axis)
    return keys


class LocalOrder:
    """``inner``: the mesh renumbered; ``vertex_inner[v]`` / ``face_inner[f]``: where a user
    vertex / face went; ``vertex_user`` / ``face_user``: the inverse. Corner order within each face
    is kept, so barycentric coordinates and per-corner frames carry over unchanged."""

    def __init__(self, mesh: "TriangleMesh"):
        # What `inner` and `edge_user` need later (not the mesh itself: the mesh caches this object).
        self._vertices, self._faces, self._edges = mesh.vertices, mesh.faces, mesh.edges
        self._degenerate_tolerance = mesh._degenerate_tolerance
        # Component by component (a sweep of one then touches only its own pages), each along the curve.
        self.vertex_user = np.lexsort((morton_keys(mesh.vertices), mesh.vertex_components)).astype(np.int32)
        self.vertex_inner = np.empty_like(self.vertex_user)
        self.vertex_inner[self.vertex_user] = np.arange(mesh.n_vertices, dtype=np.int32)
        self.face_user = np.argsort(self.vertex_inner[mesh.faces].min(axis=1), kind="stable").astype(np.int32)
        self.face_inner = np.empty_like(self.face_user)
        self.face_inner[self.face_user] = np.arange(mesh.n_faces, dtype=np.int32)

    @cached_property
    def inner(self) -> "TriangleMesh":
        """The renumbered mesh, for solvers that run on a mesh of their own (the exact solver takes
        the orders and renumbers inside the core, keeping only what its sweeps read)."""
        from .mesh import TriangleMesh  # noqa: PLC0415 - mesh.py imports this module lazily

        with warnings.catch_warnings():  # the user's mesh has warned about its defects already
            warnings.simplefilter("ignore", GeodesiaWarning)
            return TriangleMesh(self._vertices[self.vertex_user], self.vertex_inner[self._faces][self.face_user],
                                degenerate_tolerance=self._degenerate_tolerance)

    def points(self, pts: PointSet) -> PointSet:
        """User points in the inner numbering."""
        vertex = np.where(pts.vertex >= 0, self.vertex_inner[np.maximum(pts.vertex, 0)], -1).astype(np.int64)
        face = np.where(pts.face >= 0, self.face_inner[np.maximum(pts.face, 0)], -1).astype(np.int64)
        return PointSet(vertex, face, pts.bary)

    def vertices(self, vertices: np.ndarray) -> np.ndarray:
        """User vertex indices in the inner numbering (same dtype)."""
        return self.vertex_inner[vertices].astype(vertices.dtype, copy=False)

    def field(self, values: np.ndarray) -> np.ndarray:
        """A per-vertex array of the inner mesh (along its first axis) in user order."""
        return values[self.vertex_inner]

    def user_vertices(self, vertices: np.ndarray) -> np.ndarray:
        """Inner vertex indices as the user's; negative entries (none) stay -1."""
        return np.where(vertices >= 0, self.vertex_user[np.maximum(vertices, 0)], -1)

    @cached_property
    def edge_user(self) -> np.ndarray:
        """For each inner edge, the user's edge (both lists are sorted (a < b) vertex pairs)."""
        n = np.int64(len(self.vertex_user))
        pairs = np.sort(self.vertex_user[self.inner.edges], axis=1).astype(np.int64)
        user = self._edges.astype(np.int64)
        return np.searchsorted(user[:, 0] * n + user[:, 1], pairs[:, 0] * n + pairs[:, 1])

    def edge_values(self, values: np.ndarray) -> np.ndarray:
        """A per-edge array of the user's mesh in the inner edge order."""
        return np.ascontiguousarray(values[self.edge_user])
