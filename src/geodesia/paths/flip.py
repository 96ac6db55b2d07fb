"""FlipOut geodesics: Sharp & Crane 2020, "You Can Find Geodesic Paths in Triangle Meshes by Just
Flipping Edges"."""

from __future__ import annotations

import threading
import warnings
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from .. import _core
from ..errors import GeodesiaWarning, InputError, MeshError
from ..mesh import TriangleMesh
from ..points import SurfacePoints
from ..results import Path, ShortenedPath

__all__ = ["FlipGeodesicSolver", "flip_geodesic", "edge_path_along", "EdgePathAlong"]


def signpost_core(mesh: TriangleMesh, where: str) -> "_core.FlipCore":
    """A fresh signpost intrinsic triangulation of ``mesh`` (the C++ state FlipOut flips and path
    correction walks), after the checks both need: manifold, oriented, no zero-area faces or edges."""
    mesh.require_manifold(where)
    if not mesh.is_consistently_oriented:
        raise InputError(f"{where}: needs consistently oriented faces (edge {int(mesh.inconsistent_edges[0])} is not)")
    mesh.require_nondegenerate(where)
    mesh.require_positive_edges(where)
    try:
        return _core.FlipCore(mesh.connectivity, np.ascontiguousarray(mesh.edge_lengths, dtype=np.float64))
    except ValueError as exc:  # e.g. a face whose lengths violate the triangle inequality in floating point
        raise MeshError(f"{where}: {exc}") from None


class FlipGeodesicSolver:
    """Geodesic paths, loops and networks by intrinsic edge flips (FlipOut).

    A start edge path (Dijkstra, or any edge path you give) is shortened by flipping the edges
    inside its sharpest wedge until every free joint has angles ≥ π on both sides. The result is an
    *exact* polyhedral geodesic: straight across every face strip, bending only at saddle or
    boundary vertices (or pinned ones). It is locally shortest in the start path's isotopy class,
    not necessarily globally shortest: ``gd.geodesic_path(..., method="flip")`` starts from a
    fast-marching path to get the shortest one.

    Built once per mesh (a signpost intrinsic triangulation, O(n)); every query flips it and rolls
    the flips back, so queries are independent. Queries are serialised per solver and release the
    GIL. Needs a manifold, consistently oriented mesh without zero-area faces; unreferenced
    vertices are ignored.

    Parameters
    ----------
    angle_tolerance : a joint counts as straight when both its angles are ≥ π − this (radians).
    max_iterations : cap on wedge straightenings per query (0: 10⁶); hitting it warns.
    """

    def __init__(self, mesh: TriangleMesh, *, angle_tolerance: float = 1e-5, max_iterations: int = 0):
        where = "FlipGeodesicSolver"
        if not isinstance(mesh, TriangleMesh):
            raise InputError(f"{where}: mesh must be a TriangleMesh; got {type(mesh).__name__}")
        self._core = signpost_core(mesh, where)
        if not (np.isfinite(angle_tolerance) and 0 <= angle_tolerance < np.pi):
            raise InputError(f"{where}: angle_tolerance must be in [0, pi); got {angle_tolerance!r}")
        if int(max_iterations) < 0:
            raise InputError(f"{where}: max_iterations must be >= 0; got {max_iterations!r}")
        self.mesh = mesh
        self.angle_tolerance = float(angle_tolerance)
        self.max_iterations = int(max_iterations)
        self._helpers: dict = {}
        self._exact_lock = threading.Lock()
        self._referenced = np.ones(mesh.n_vertices, bool)
        self._referenced[np.asarray(mesh.unreferenced_vertices, dtype=np.int64)] = False

    # ------------------------------------------------------------------ queries
    def path(self, v0: int, v1: int, *, start: str = "dijkstra") -> ShortenedPath:
        """A geodesic from ``v0`` to ``v1``, shortened from a start path:

        ``"dijkstra"`` (as potpourri3d): the shortest edge path; fastest, but the result keeps that
        path's isotopy class, so it can be a longer local geodesic (measured: up to a few % on
        meshes with many saddles). ``"fast_marching"``: the better of the Dijkstra start and the
        fast-marching back-trace's strip (`edge_path_along`). ``"exact"``: the exact path's strip with
        its sides kept, which always lands on the globally shortest geodesic (it costs an exact
        point-to-point query)."""
        v0, v1 = self._vertices([v0, v1], "path", 2)
        if start not in ("dijkstra", "fast_marching", "exact"):
            raise InputError(f"path: start must be 'dijkstra', 'fast_marching' or 'exact'; got {start!r}")
        if v0 == v1:
            raise InputError(f"path: the endpoints are the same vertex {v0}")
        if start == "dijkstra":
            return self._run([[v0, v1]], [False])[0]
        from .backtrace import backtrace_path

        if start == "exact":
            exact = self._helper("exact")
            with self._exact_lock:  # distance and path_to share the solver's last-query state
                exact.distance(v0, targets=v1)
                along = edge_path_along(self.mesh, exact.path_to(v1))
            return self.shorten(along.vertices, keep_left=along.left, keep_right=along.right)
        field = self._helper("fast_marching").distance(v0, targets=v1)
        along = edge_path_along(self.mesh, backtrace_path(self.mesh, field, v1, v0))
        return min(self.shorten(along.vertices), self._run([[v0, v1]], [False])[0], key=lambda p: p.length)

    def path_through(self, vertices: Sequence[int], *, pin: bool = True) -> ShortenedPath:
        """A geodesic through the waypoints (Dijkstra legs between consecutive ones, then shortened).
        ``pin=True`` keeps the curve on every waypoint; ``pin=False`` lets interior waypoints go."""
        vs = self._vertices(vertices, "path_through", 2)
        return self._run([vs], [False], marked=vs if pin else ())[0]

    def loop(self, vertices: Sequence[int], *, min_relative_length: float = 0.0) -> ShortenedPath:
        """A closed geodesic from the loop of Dijkstra legs through ``vertices`` (the first one is
        not repeated at the end). A contractible loop shrinks until it vanishes (an empty path,
        with a warning) or falls below ``min_relative_length`` times its start length."""
        if not (np.isfinite(min_relative_length) and 0 <= min_relative_length < 1):
            raise InputError(f"loop: min_relative_length must be in [0, 1); got {min_relative_length!r}")
        vs = self._vertices(vertices, "loop", 1)
        return self._run([vs], [True], min_relative_length=min_relative_length)[0]

    def network(self, paths: Sequence[Sequence[int]]) -> list[ShortenedPath]:
        """Several paths shortened together: every path's endpoints (and waypoints) are pinned
        junctions for all of them, and the paths never cross each other."""
        if isinstance(paths, np.ndarray) and paths.ndim == 1 or not len(paths):
            raise InputError("network: give a list of vertex sequences")
        seqs = [self._vertices(p, "network", 2) for p in paths]
        marked = sorted({v for s in seqs for v in s})
        return self._run(seqs, [False] * len(seqs), marked=marked)

    def shorten(self, vertices: Sequence[int], *, closed: bool = False, keep_left: Sequence[int] = (),
                keep_right: Sequence[int] = ()) -> ShortenedPath:
        """Shorten a given vertex path: consecutive vertices that share an edge are joined by it
        (others by a Dijkstra leg). Where the path runs through a cone vertex (angle sum < 2π) it may
        slide off either side; ``keep_left`` / ``keep_right`` name vertices the curve must keep on
        its left / right (e.g. from `edge_path_along`), which pins down the isotopy class."""
        vs = self._vertices(vertices, "shorten", 1 if closed else 2)
        side = []
        if len(keep_left) or len(keep_right):
            side = np.zeros(self.mesh.n_vertices, dtype=np.int64)
            side[self._vertices(keep_left, "shorten", 0)] = 1
            side[self._vertices(keep_right, "shorten", 0)] = -1
            side = side.tolist()
        return self._run([vs], [bool(closed)], dijkstra=False, keep_side=side)[0]

    def bezier(self, control_vertices: Sequence[int], subdivisions: int = 4) -> tuple[ShortenedPath, SurfacePoints]:
        """A geodesic Bézier curve: de Casteljau's construction with geodesic segments (Sharp &
        Crane 2020, after Morera, Velho & Carvalho 2008). The control polygon (Dijkstra legs through
        ``control_vertices``, shortened with the controls pinned) is split at arc-length midpoints
        (new intrinsic vertices on edges; an existing vertex within 1e-4 of the segment is reused),
        repeatedly, ``subdivisions`` times. Returns the refined polygon as a path (it converges to
        the curve) and the on-curve points B(k / 2^subdivisions), k = 0 … 2^subdivisions, as
        `SurfacePoints`. On a plane this is the ordinary Bézier curve."""
        vs = self._vertices(control_vertices, "bezier", 2)
        if isinstance(subdivisions, bool) or not isinstance(subdivisions, (int, np.integer)) or not 0 <= subdivisions <= 12:
            raise InputError(f"bezier: subdivisions must be an integer in [0, 12]; got {subdivisions!r}")
        try:
            faces, bary, cf, cb, length, traced = self._core.bezier(vs, int(subdivisions), self.angle_tolerance,
                                                                    self.max_iterations)
        except ValueError as exc:
            raise InputError(f"bezier: {exc}") from None
        if not traced:
            warnings.warn("FlipGeodesicSolver.bezier: an intrinsic edge's trace missed its end (round-off)",
                          GeodesiaWarning, stacklevel=2)
        points = np.einsum("kc,kcd->kd", bary, self.mesh.vertices[self.mesh.faces[faces]])
        points.flags.writeable = False
        path = ShortenedPath(points=points, surface_points=SurfacePoints(faces, bary), length=float(length),
                             closed=False, vertices=np.asarray(vs, dtype=np.int64), max_bend=0.0, iterations=0)
        return path, SurfacePoints(cf, cb)

    # ------------------------------------------------------------------ plumbing
    def _helper(self, method: str):
        """The distance solver a start path comes from, built on first use and kept."""
        if method not in self._helpers:
            from ..distance import SOLVERS

            self._helpers[method] = SOLVERS[method](self.mesh)
        return self._helpers[method]

    def _vertices(self, vertices: Any, where: str, minimum: int) -> list[int]:
        arr = np.asarray(vertices)
        if arr.ndim != 1 or arr.dtype.kind not in "iu" and not (arr.size == 0):
            raise InputError(f"{where}: vertices must be a 1-D sequence of vertex indices; got {vertices!r}")
        vs = [int(v) for v in arr]
        if len(vs) < minimum:
            raise InputError(f"{where}: needs at least {minimum} vertices; got {len(vs)}")
        n = self.mesh.n_vertices
        for v in vs:
            if not 0 <= v < n:
                raise InputError(f"{where}: vertex {v} is out of range [0, {n})")
            if not self._referenced[v]:
                raise InputError(f"{where}: vertex {v} is on no face")
        return vs

    def _run(self, sequences, closed, *, marked=(), dijkstra=True, min_relative_length=0.0,
             keep_side=()) -> list[ShortenedPath]:
        try:
            raw, iterations, capped = self._core.run(
                [list(s) for s in sequences], list(closed), [int(v) for v in marked], dijkstra,
                self.angle_tolerance, self.max_iterations, float(min_relative_length), list(keep_side))
        except ValueError as exc:  # e.g. two vertices in different components
            raise InputError(f"FlipGeodesicSolver: {exc}") from None
        if capped:
            warnings.warn(f"FlipGeodesicSolver: stopped at max_iterations={self.max_iterations}; "
                          "the path is shorter but not yet straight", GeodesiaWarning, stacklevel=3)
        out = []
        for (faces, bary, vertices, length, bend, traced), is_closed in zip(raw, closed):
            if not traced:
                warnings.warn("FlipGeodesicSolver: an intrinsic edge's trace on the surface missed its end "
                              "(round-off); the polyline may skip a face", GeodesiaWarning, stacklevel=3)
            if is_closed and len(faces) > 1:  # the loop's last point repeats its first
                faces, bary = faces[:-1], bary[:-1]
            if is_closed and len(faces) == 0:
                warnings.warn("FlipGeodesicSolver: the loop shrank to a point (it is contractible)",
                              GeodesiaWarning, stacklevel=3)
            sp = SurfacePoints(faces, bary)
            points = np.einsum("kc,kcd->kd", bary, self.mesh.vertices[self.mesh.faces[faces]])
            points.flags.writeable = False
            vertices = np.asarray(vertices, dtype=np.int64)
            vertices.flags.writeable = False
            out.append(ShortenedPath(points=points, surface_points=sp, length=float(length), closed=is_closed,
                                     vertices=vertices, max_bend=float(bend), iterations=int(iterations)))
        return out


def flip_geodesic(mesh: TriangleMesh, vertex_sequence: Sequence[int], closed: bool = False) -> ShortenedPath:
    """FlipOut in one call: the geodesic through ``vertex_sequence`` (pinned waypoints; two vertices
    give the shortened Dijkstra path), or the closed geodesic loop through it with ``closed=True``."""
    solver = FlipGeodesicSolver(mesh)
    if closed:
        return solver.loop(vertex_sequence)
    return solver.path_through(vertex_sequence)


@dataclass(frozen=True)
class EdgePathAlong:
    """`edge_path_along`'s answer: the vertex path and the vertices left and right of the polyline."""

    vertices: list
    left: list
    right: list


def edge_path_along(mesh: TriangleMesh, path: Path) -> EdgePathAlong:
    """A vertex path homotopic to a polyline ``path`` between two vertices: the vertices on the
    left of every crossed edge, plus the crossed edges' left and right vertices. The strip between
    path and polyline holds no vertex, so shortening it with ``keep_left=left,
    keep_right=right`` (`FlipGeodesicSolver.shorten`) lands on the geodesic nearest the polyline."""
    sp = path.surface_points
    faces, bary = np.asarray(sp.faces), np.asarray(sp.barycentric)
    tri = mesh.faces
    chain: list[int] = []
    left: set[int] = set()
    right: set[int] = set()

    def vertex_at(i: int) -> int | None:
        k = int(np.argmax(bary[i]))
        return int(tri[faces[i], k]) if bary[i, k] > 1 - 1e-9 else None

    def edge_at(i: int) -> tuple[int, int] | None:
        zero = np.flatnonzero(bary[i] < 1e-12)
        if len(zero) != 1:
            return None
        k = int(zero[0])
        return int(tri[faces[i], (k + 1) % 3]), int(tri[faces[i], (k + 2) % 3])

    def faces_holding(i: int) -> set[int]:
        v = vertex_at(i)
        if v is not None:
            return set(int(f) for f in mesh.vertex_faces(v))
        e = edge_at(i)
        if e is not None:  # an edge point: both faces of the edge
            return set(int(f) for f in mesh.vertex_faces(e[0])) & set(int(f) for f in mesh.vertex_faces(e[1]))
        return {int(faces[i])}

    for i in range(len(faces)):
        v = vertex_at(i)
        if v is None and i + 1 < len(faces):
            e = edge_at(i)
            common = faces_holding(i) & faces_holding(i + 1) if e is not None else set()
            if not common:
                continue  # inside a face: no edge crossed here
            a, b = e
            # In the face after the crossing (counter-clockwise), the crossed edge runs left -> right.
            row = [int(x) for x in tri[min(common)]]
            v, w = (a, b) if (row.index(a) + 1) % 3 == row.index(b) else (b, a)
            left.add(v)
            right.add(w)
        if v is not None and (not chain or chain[-1] != v):
            chain.append(v)
    on_curve = {vertex_at(i) for i in range(len(faces))} - {None}
    both = left & right
    return EdgePathAlong(chain, sorted(left - both - on_curve), sorted(right - both - on_curve))
