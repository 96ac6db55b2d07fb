"""Exact polyhedral geodesic distances by window propagation.

The exact distance on the piecewise-flat surface: windows of light (an interval of an edge lit by
an unfolded source) propagate face to face in order of their minimum distance (continuous
Dijkstra), with saddle and boundary vertices acting as new sources. Pruning keeps only windows
that can still carry a shortest path: the vertex filter (a window longer at its ends than the
path through the edge's endpoints) and the "one angle" rule at each face's apex.
"""

from __future__ import annotations

import os
import warnings
from typing import Any

import numpy as np

from .. import _core
from ..errors import GeodesiaWarning, InputError, SolverError
from ..mesh import TriangleMesh
from ..points import SurfacePoints, as_points
from ..results import Path, PropagationResult
from ._front import as_target_vertices, check_max_distance

__all__ = ["ExactSolver"]


class ExactSolver:
    """Exact geodesic distances on a triangle mesh (vertex and face-point sources).

    Parameters
    ----------
    mesh : TriangleMesh
        Edge-manifold and consistently oriented (non-manifold input is refused naming the first
        bad edge). Zero-area faces are crossed as slits (folded ones, whose apex lies beyond the
        long side, are not: `GeodesiaWarning`). Bow-tie vertices connect their fans. Boundaries,
        several components and unreferenced vertices (inf) are fine.
    epsilon : float, optional
        0 (default): exact. In (0, 1): the approximate mode — windows of one edge merge into one
        lit by a virtual source (Surazhsky et al. 2005, §4) while the error bound each window
        carries stays below ε/(1+ε) of its distance, so every distance is within ``epsilon``
        relative of the exact one (|d − d*| ≤ ε·d*, either side). Fewer windows, faster.
        ``solver.last_merges`` counts the merges of the last query; `path_to` needs ε = 0.
    max_windows : int, optional
        Safety cap on propagated windows (default 400 × n_faces): beyond it `SolverError`, so a
        numerical failure can never hang.
    threads : {1, 2}, optional
        Threads for a full sweep (no ``targets``, no ``max_distance``: those stop on one global
        queue's minimum). With 2, each thread propagates the windows of alternate wedges of the
        mesh around the first source and mails the other the windows that cross over; the
        distances are the same (the approximate mode keeps its bound). Default: 2 when this
        process may use two or more cores and the mesh has at least 10,000 faces (below, a sweep
        takes a few ms and two threads gain nothing), else 1.
        ``solver.last_threads`` tells what the last query used.

    Notes
    -----
    Mitchell, Mount & Papadimitriou 1987; Surazhsky et al. 2005; the window filters of Xin & Wang
    2009 (Chen–Han windows without interval intersections). Exact up to floating point (1e-12
    relative on developable meshes). ``solver.last_windows`` counts the windows of the last query.

    Examples
    --------
    >>> import geodesia as gd
    >>> mesh = gd.examples.cylinder(32, 9)
    >>> d = gd.ExactSolver(mesh).distance(0)
    >>> bool(abs(d - mesh.analytic_distance(0)).max() < 1e-12)
    True
    """

    def __init__(self, mesh: TriangleMesh, *, epsilon: float = 0.0, max_windows: int | None = None,
                 threads: int | None = None):
        if not isinstance(mesh, TriangleMesh):
            raise InputError(f"ExactSolver: mesh must be a TriangleMesh; got {type(mesh).__name__}")
        if not (isinstance(epsilon, (int, float, np.floating)) and 0 <= float(epsilon) < 1):
            raise InputError(f"ExactSolver: epsilon must be a number in [0, 1); got {epsilon!r}")
        mesh.require_manifold("ExactSolver") if len(mesh.nonmanifold_edges) else None
        if len(mesh.inconsistent_edges):
            e = int(mesh.inconsistent_edges[0])
            raise InputError(f"ExactSolver: needs consistently oriented faces; edge {e} {mesh.edges[e].tolist()} is not")
        mesh.require_positive_edges("ExactSolver")
        if threads is None:
            threads = 2 if _usable_cores() >= 2 and mesh.n_faces >= 10_000 else 1
        if isinstance(threads, bool) or threads not in (1, 2):
            raise InputError(f"ExactSolver: threads must be 1 or 2; got {threads!r}")
        self.threads = int(threads)
        self.mesh = mesh
        # The sweeps run in the mesh's locality order (renumbered inside the core; answers come
        # back in this mesh's numbering) from _LOCAL_ORDER_FROM faces.
        orders = mesh._local_order.core_orders if mesh.n_faces >= _LOCAL_ORDER_FROM else (np.zeros(0, np.int32),) * 2
        self._em = _core.ExactGeodesicMesh(mesh.connectivity, np.ascontiguousarray(mesh.edge_lengths), *orders)
        if self._em.n_degenerate:
            warnings.warn(f"ExactSolver: {self._em.n_degenerate} folded zero-area face(s) are not crossed by "
                          "shortest paths; distances just beyond them may be slightly long", GeodesiaWarning, stacklevel=2)
        self._max_windows = 0 if max_windows is None else int(max_windows)
        self.epsilon = float(epsilon)
        self.last_windows = 0
        self.last_merges = 0
        self.last_threads = 0
        self._last = None
        self._graph = None

    def propagate(self, sources: Any, *, max_distance: float | None = None, targets: Any = None) -> PropagationResult:
        """Exact distances and nearest-source labels (geodesic Voronoi); ``predecessor`` is -1."""
        dist, label = self._run(sources, max_distance, targets, "ExactSolver.propagate")
        result = PropagationResult(dist, label.astype(np.int64), np.full(len(dist), -1, dtype=np.int64))
        for a in (result.distance, result.nearest_source, result.predecessor):
            a.flags.writeable = False
        return result

    def distance(self, sources: Any, *, max_distance: float | None = None, targets: Any = None) -> np.ndarray:
        """(n_vertices,) exact distance to the nearest source; inf where unreachable.

        ``targets``: stop once their distances are final (others may be larger or inf); a near
        pair costs a small fraction of a full sweep. ``max_distance``: inf beyond it.
        """
        return self._run(sources, max_distance, targets, "ExactSolver.distance")[0]

    def _run(self, sources: Any, max_distance: Any, targets: Any, where: str):
        pts = as_points(self.mesh, sources, where)
        limit = check_max_distance(max_distance, where)
        target_vertices = as_target_vertices(self.mesh, targets, where)
        offsets = self.mesh.connectivity.vertex_face_offsets
        lonely = [int(v) for v in pts.vertex[pts.is_vertex] if offsets[v] == offsets[v + 1]]
        keep = np.array([not (v >= 0 and offsets[v] == offsets[v + 1]) for v in pts.vertex], dtype=bool)
        sp = _surface(self.mesh, pts, keep)
        try:
            positions, upper = self._target_bounds(pts, target_vertices)
            if self.threads > 1 and not len(target_vertices):  # the positions split the mesh
                positions = np.ascontiguousarray(self.mesh.vertices, dtype=np.float64)
            dist, label, windows, _, *arrival, merges, used = self._em.run(sp[0], sp[1], sp[2], limit, target_vertices,
                                                                      self._max_windows, positions, upper,
                                                                      self.epsilon, self.threads)
        except RuntimeError as exc:
            raise SolverError(f"{where}: {exc}") from None
        self.last_windows = int(windows)
        self.last_merges = int(merges)
        self.last_threads = int(used)
        for v in lonely:
            dist[v] = 0.0
        self._last = (pts, dist.copy(), arrival)
        return dist, label

    def _target_bounds(self, pts, target_vertices: np.ndarray):
        """For a few targets: vertex positions (a straight-line lower bound past each window; the
        edge lengths are the 3D ones) and graph distances (edge paths: upper bounds from the start)."""
        if not 0 < len(target_vertices) <= 8:
            return np.empty((0, 3)), np.empty(0)
        if self._graph is None:
            from .graph import GraphSolver  # noqa: PLC0415 - only point-to-point queries need it

            self._graph = GraphSolver(self.mesh)
        upper = self._graph.distance(pts.as_surface_points(self.mesh), targets=target_vertices)[target_vertices]
        return np.ascontiguousarray(self.mesh.vertices), np.ascontiguousarray(upper, dtype=np.float64)

    def distance_at(self, points: Any) -> np.ndarray:
        """Exact distance from the last query's sources to each of ``points`` (vertices or face
        points), as a (k,) array.

        A vertex is read from the last field. A face point p is answered by symmetry: one
        propagation from p, stopped once the sources' vertices are final (the point-to-point
        pruning keeps it local for a few sources), d(p) = min over them. Exact for vertex
        sources; a face-point source s contributes min over its face's corners c of
        d(p, c) + |c − s| (and |p − s| when p and s share a face), an upper bound.
        """
        where = "ExactSolver.distance_at"
        if self._last is None:
            raise InputError(f"{where}: call distance() or propagate() first")
        src, dist, _ = self._last
        q = as_points(self.mesh, points, where, name="points")
        out = np.empty(len(q))
        entries = self._source_entries(src)
        for i in range(len(q)):
            if q.is_vertex[i]:
                out[i] = dist[q.vertex[i]]
                continue
            d_p, _ = self._run_from_point(int(q.face[i]), q.bary[i], entries[2], where)
            out[i] = self._best_entry(d_p, int(q.face[i]), q.bary[i], entries)[0]
        return out

    def _source_entries(self, src):
        """How a symmetric run from a point reaches the sources: the source vertices (on a face),
        the face-point sources (face, barycentric), and the vertices to stop at (both kinds)."""
        src_vertices = np.unique(src.vertex[src.is_vertex]).astype(np.int64)
        offsets = self.mesh.connectivity.vertex_face_offsets
        src_vertices = src_vertices[offsets[src_vertices] < offsets[src_vertices + 1]]  # on a face
        face_sources = [(int(f), b) for f, b, v in zip(src.face, src.bary, src.vertex) if v < 0]
        corners = np.unique(np.concatenate([self.mesh.faces[f] for f, _ in face_sources])) if face_sources else \
            np.zeros(0, np.int64)
        return src_vertices, face_sources, np.unique(np.concatenate([src_vertices, corners])).astype(np.int64)

    def _run_from_point(self, f: int, b: np.ndarray, targets: np.ndarray, where: str):
        """One propagation from the face point (f, b), stopped once ``targets`` are final: the
        distances and the arrival records (for `exact_path`)."""
        here = SurfacePoints(np.array([f]), b[None])
        positions, upper = self._target_bounds(as_points(self.mesh, here, where), targets)
        try:
            d_p, _, _, _, *arrival, _, _ = self._em.run(np.array([f], np.int32), np.ascontiguousarray(b[None]),
                                                     np.zeros(1, np.int32), np.inf, targets, self._max_windows,
                                                     positions, upper, self.epsilon)
        except RuntimeError as exc:
            raise SolverError(f"{where}: {exc}") from None
        return d_p, arrival

    def _best_entry(self, d_p: np.ndarray, f: int, b: np.ndarray, entries):
        """(distance, via, tail) of the shortest way from the point (f, b) into the sources: via a
        source vertex (tail None), through a corner ``via`` of a face-point source's face (tail =
        that source), or straight when both share a face (via = -1). Exact for vertex sources."""
        src_vertices, face_sources, _ = entries
        p = b @ self.mesh.vertices[self.mesh.faces[f]]
        best, via, tail = np.inf, -1, None
        for v in src_vertices:
            if d_p[v] < best:
                best, via, tail = float(d_p[v]), int(v), None
        for g, bs in face_sources:
            s_pos = bs @ self.mesh.vertices[self.mesh.faces[g]]
            if g == f and np.linalg.norm(p - s_pos) < best:
                best, via, tail = float(np.linalg.norm(p - s_pos)), -1, (g, bs)
            for c in self.mesh.faces[g]:
                value = float(d_p[c] + np.linalg.norm(self.mesh.vertices[c] - s_pos))
                if value < best:
                    best, via, tail = value, int(c), (g, bs)
        return best, via, tail

    def path_to(self, target: Any) -> Path:
        """The exact shortest path from the last query's sources to ``target`` (a vertex or a
        face point).

        From a vertex it walks straight back along the recorded arrival direction (a
        straightest-geodesic trace, straight in the unfolding) to the path's last bend — a saddle
        or boundary vertex — and on to the source. A face-point target p is answered by symmetry,
        as `distance_at` does: one propagation from p, stopped once the sources' vertices are
        final, and the path from p to the nearest of them, reversed (exact for vertex sources;
        with face-point sources, through their face's best corner — an upper bound). Call
        `distance` or `propagate` first.
        """
        where = "ExactSolver.path_to"
        if self.epsilon > 0:
            raise InputError(f"{where}: exact paths need epsilon=0 (merged windows have virtual sources); "
                             f"this solver has epsilon={self.epsilon}")
        if self._last is None:
            raise InputError(f"{where}: call distance() or propagate() first")
        pts, dist, arrival = self._last
        dst = as_points(self.mesh, target, where, name="target")
        if len(dst) != 1:
            raise InputError(f"{where}: give one target")
        vertices = np.ascontiguousarray(self.mesh.vertices)
        if dst.is_vertex[0]:
            v = int(dst.vertex[0])
            if not np.isfinite(dist[v]):
                raise InputError(f"{where}: the target is not reachable from the sources")
            faces, bary = self._em.path(vertices, dist, *arrival, v)
            return Path.on_surface(self.mesh, SurfacePoints(faces[::-1], bary[::-1]))
        return self._path_from_face_point(pts, dst, where)

    def _path_from_face_point(self, pts, dst, where: str) -> Path:
        f, b = int(dst.face[0]), dst.bary[0]
        entries = self._source_entries(pts)
        d_p, back = self._run_from_point(f, b, entries[2], where)
        best, via, tail = self._best_entry(d_p, f, b, entries)
        if not np.isfinite(best):
            raise InputError(f"{where}: the target is not reachable from the sources")
        if via < 0:  # source and target share a face
            return Path.on_surface(self.mesh, SurfacePoints(np.array([tail[0], f]), np.vstack([tail[1], b])))
        faces, bary = self._em.path(np.ascontiguousarray(self.mesh.vertices), d_p, *back, via)  # via → p
        if tail is not None:  # from the face-point source into its corner `via`
            faces, bary = np.concatenate([[tail[0]], faces]), np.vstack([tail[1], bary])
        return Path.on_surface(self.mesh, SurfacePoints(faces, bary))


# Below this many faces a sweep's records fit in the caches in any order (renumbering gained
# spot and fertility 1.5-4 %), while building the order and the core's renumbered copy was over a
# quarter of the solver's peak memory (spot: 0.9 of 3.2 MiB; the issue asks for half of
# pygeodesic's, 6.4 MiB there).
_LOCAL_ORDER_FROM = 10_000


def _usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _surface(mesh: TriangleMesh, pts, keep: np.ndarray):
    """(faces, barycentric, labels) of the referenced sources, vertices as one-hot corners."""
    idx = np.flatnonzero(keep)
    sub = type(pts)(pts.vertex[idx], pts.face[idx], pts.bary[idx])
    surf = sub.as_surface_points(mesh) if len(idx) else None
    if surf is None:
        return np.zeros(0, np.int32), np.zeros((0, 3)), np.zeros(0, np.int32)
    return (np.ascontiguousarray(surf.faces, dtype=np.int32), np.ascontiguousarray(surf.barycentric),
            idx.astype(np.int32))
