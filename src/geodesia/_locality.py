"""A mesh's locality order: the numbering the front solvers run in.

Front propagations (windows, fast marching, virtual sources, Dijkstra) touch a vertex's and its
faces' records in the order the front reaches them, which is spatial. On a mesh stored in no
spatial order (armadillo: 69 % of its edges join vertices more than 512 indices apart) nearly
every step is a cache miss. Renumbered — vertices grouped by connected component (a sweep of one
then touches only its pages) and along a Z-order (Morton) curve of their positions within each,
faces following their smallest vertex — neighbours share cache lines and pages: on armadillo the
exact sweep takes 0.82× the time, fast marching 0.70×, virtual sources 0.75×. (Dijkstra, 0.85×,
keeps the mesh's numbering: building the renumbered copy cost its first search on a mesh 3–4×.)

A mesh already in a local order is left as it is: renumbering the macaque (0 % far edges: it
comes from a subdivision) made fast marching 8 % and Dijkstra 10 % slower, fandisk 4–6 %. The
test is the share of far edges (more than 512 indices apart; ~5 % along the curve): above 15 %
the mesh is renumbered.

Solvers map their inputs and outputs through the order, so users only ever see their numbering.
"""

from __future__ import annotations

import weakref
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from .points import PointSet

if TYPE_CHECKING:
    from .mesh import TriangleMesh

_MORTON_BITS = 10  # 1024 cells per axis: a few vertices per cell on meshes of a million
_FAR = 512  # index distance of a "far" edge (8 bytes a vertex: 4 KiB, a page of doubles)
_FAR_SHARE = 0.15  # renumber above this share of far edges


def morton_keys(points: np.ndarray, bits: int = _MORTON_BITS) -> np.ndarray:
    """Z-order keys of (n, 3) points quantised to ``2**bits`` cells (bits ≤ 10) per axis of their
    bounding cube: each axis's bits spread two apart by the usual masks, then interleaved."""
    # Column by column: numpy's min(axis=0) over (n, 3) is twenty times slower.
    lo = np.array([points[:, k].min() for k in range(3)])
    extent = float(max(points[:, k].max() - lo[k] for k in range(3)))
    cells = ((points - lo) * ((2**bits - 1) / extent if extent > 0 else 0.0)).astype(np.uint64)
    keys = np.zeros(len(points), np.uint64)
    for axis in range(3):
        x = cells[:, axis]
        for shift, mask in ((16, 0x030000FF), (8, 0x0300F00F), (4, 0x030C30C3), (2, 0x09249249)):
            x = (x | (x << np.uint64(shift))) & np.uint64(mask)
        keys |= x << np.uint64(axis)
    return keys


def far_edge_share(edges: np.ndarray) -> float:
    """The share of edges whose vertices are more than `_FAR` indices apart."""
    if not len(edges):
        return 0.0
    return float(np.mean(np.abs(edges[:, 1].astype(np.int64) - edges[:, 0]) > _FAR))


class LocalOrder:
    """``inner``: the mesh the solvers run on; ``vertex_inner[v]`` / ``face_inner[f]``: where a
    user vertex / face went; ``vertex_user`` / ``face_user``: the inverse (all None when the mesh
    is kept as it is, ``identity``). Corner order within each face is kept, so barycentric
    coordinates and per-corner frames carry over unchanged."""

    def __init__(self, mesh: "TriangleMesh"):
        self.identity = far_edge_share(mesh.edges) <= _FAR_SHARE
        self.vertex_user = self.vertex_inner = self.face_user = self.face_inner = None
        if self.identity:
            self._mesh_ref = weakref.ref(mesh)  # the mesh caches this object: no cycle
            return
        # One sort key: the component (unreferenced vertices first) above the 30 curve bits.
        key = (mesh.vertex_components.astype(np.int64) + 1).astype(np.uint64) << np.uint64(30)
        self.vertex_user = np.argsort(key | morton_keys(mesh.vertices)).astype(np.int32)
        self.vertex_inner = _inverse(self.vertex_user)
        corners = self.vertex_inner[mesh.faces]
        self.face_user = np.argsort(np.minimum(np.minimum(corners[:, 0], corners[:, 1]), corners[:, 2])).astype(np.int32)
        self.face_inner = _inverse(self.face_user)
        # What `inner` and `edge_user` need later (not the mesh itself: it caches this object).
        self._vertices, self._faces, self._edges = mesh.vertices, mesh.faces, mesh.edges
        self._degenerate = (mesh._degenerate_tolerance, mesh.degenerate_faces)

    @property
    def core_orders(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertex_user, face_user) for a core that renumbers inside (empty: keep the numbering)."""
        if self.identity:
            return np.zeros(0, np.int32), np.zeros(0, np.int32)
        return self.vertex_user, self.face_user

    @cached_property
    def inner(self) -> "TriangleMesh":
        """The renumbered mesh, for solvers that run on a mesh of their own (the exact solver takes
        `core_orders` and renumbers inside the core, keeping only what its sweeps read)."""
        if self.identity:
            return self._mesh_ref()
        from .mesh import TriangleMesh  # noqa: PLC0415 - mesh.py imports this module lazily

        tolerance, degenerate = self._degenerate
        return TriangleMesh._renumbered(self._vertices[self.vertex_user], self.vertex_inner[self._faces][self.face_user],
                                        tolerance, np.sort(self.face_inner[degenerate]))

    def points(self, pts: PointSet) -> PointSet:
        """User points in the inner numbering."""
        if self.identity:
            return pts
        vertex = np.where(pts.vertex >= 0, self.vertex_inner[np.maximum(pts.vertex, 0)], -1).astype(np.int64)
        face = np.where(pts.face >= 0, self.face_inner[np.maximum(pts.face, 0)], -1).astype(np.int64)
        return PointSet(vertex, face, pts.bary)

    def vertices(self, vertices: np.ndarray) -> np.ndarray:
        """User vertex indices in the inner numbering (same dtype)."""
        return vertices if self.identity else self.vertex_inner[vertices].astype(vertices.dtype, copy=False)

    def field(self, values: np.ndarray) -> np.ndarray:
        """A per-vertex array of the inner mesh (along its first axis) in user order."""
        return values if self.identity else np.take(values, self._gather, axis=0)

    @cached_property
    def _gather(self) -> np.ndarray:
        # `field`'s index as intp: numpy converts an int32 index on every call (ogre: 240 µs a
        # field with `values[vertex_inner]`, 105 µs with this).
        return self.vertex_inner.astype(np.intp)

    def rows(self, values: np.ndarray) -> np.ndarray:
        """Per-vertex data of the user's mesh (along the last axis) in inner order."""
        return values if self.identity else np.ascontiguousarray(values[..., self.vertex_user])

    @cached_property
    def edge_user(self) -> np.ndarray:
        """For each inner edge, the user's edge (both lists are sorted (a < b) vertex pairs)."""
        n = np.int64(len(self.vertex_user))
        pairs = np.sort(self.vertex_user[self.inner.edges], axis=1).astype(np.int64)
        user = self._edges.astype(np.int64)
        return np.searchsorted(user[:, 0] * n + user[:, 1], pairs[:, 0] * n + pairs[:, 1])

    def edge_values(self, values: np.ndarray) -> np.ndarray:
        """A per-edge array of the user's mesh in the inner edge order."""
        return np.ascontiguousarray(values if self.identity else values[self.edge_user])


def _inverse(order: np.ndarray) -> np.ndarray:
    out = np.empty_like(order)
    out[order] = np.arange(len(order), dtype=order.dtype)
    return out
