"""Straightest geodesics and the exponential map (Polthier & Schmies, "Straightest geodesics on
polyhedral surfaces", 1998)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import _core
from ..errors import InputError
from ..mesh import TriangleMesh
from ..points import _BARY_NEGATIVE_TOL, _BARY_SUM_TOL, _VERTEX_SNAP_TOL, SurfacePoint, SurfacePoints, as_points
from ..results import Path, TraceResult

__all__ = ["trace_geodesic", "trace_geodesics", "exp_map"]


def _start(mesh: TriangleMesh, start: Any, direction: np.ndarray, where: str) -> tuple[int, Any]:
    """(face, barycentric) to start from, or (-1, vertex) for a vertex (its start corner, the one
    whose wedge contains the direction, is chosen in C++). Plain vertex indices and single
    `SurfacePoint`s skip the general point parser (this is a per-call hot path)."""
    if isinstance(start, (int, np.integer)) and not isinstance(start, (bool, np.bool_)):
        v = int(start)
        if not 0 <= v < mesh.n_vertices:
            raise InputError(f"{where}: start vertex {v} is out of range [0, {mesh.n_vertices})")
    elif isinstance(start, SurfacePoint) and isinstance(start.face, (int, np.integer)):
        f, b = int(start.face), start.barycentric
        if not 0 <= f < mesh.n_faces:
            raise InputError(f"{where}: start face {f} is out of range for a mesh with {mesh.n_faces} faces")
        total = math.fsum(b) if len(b) == 3 else math.nan  # NaN or inf anywhere makes this fail
        if not (abs(total - 1.0) <= _BARY_SUM_TOL and min(b) >= -_BARY_NEGATIVE_TOL):
            raise InputError(f"{where}: start barycentric {list(b)} must be 3 finite numbers >= 0 summing to 1")
        w = [max(x, 0.0) for x in b]
        total = w[0] + w[1] + w[2]
        w = [x / total for x in w]
        k = max(range(3), key=w.__getitem__)
        if w[k] < 1.0 - _VERTEX_SNAP_TOL:
            return f, np.array(w)
        v = int(mesh.faces[f, k])
    else:
        pts = as_points(mesh, start, where, name="start")
        if len(pts) != 1:
            raise InputError(f"{where}: give one start point")
        if not pts.is_vertex[0]:
            return int(pts.face[0]), pts.bary[0]
        v = int(pts.vertex[0])
    return -1, v  # a vertex start: (-1, vertex)


def trace_geodesic(mesh: TriangleMesh, start: Any, direction: Any, length: float) -> TraceResult:
    """Walk ``length`` along the straightest geodesic from ``start`` in ``direction``.

    Parameters
    ----------
    start : a vertex or `SurfacePoint`.
    direction : a 3D vector, projected onto the start face's plane (for a vertex start, the
        incident face whose corner wedge contains it).
    length : distance to travel (≥ 0).

    Notes
    -----
    Polthier & Schmies 1998, in C++: inside faces the line is straight; crossing an edge the next
    face is unfolded into the current plane; through a vertex the curve leaves so that the total
    angle is split in half on both sides (on flat and developable meshes this is the straight
    unfolded line; at cone points it is their "straightest" choice). Stops at the boundary
    (``hit_boundary``) and at non-manifold edges. O(faces crossed). Needs consistently
    oriented faces.
    """
    where = "trace_geodesic"
    if not isinstance(mesh, TriangleMesh):
        raise InputError(f"{where}: mesh must be a TriangleMesh; got {type(mesh).__name__}")
    if not mesh.is_consistently_oriented:
        raise InputError(f"{where}: needs consistently oriented faces (edge {int(mesh.inconsistent_edges[0])} is not)")
    try:
        d = np.asarray(direction, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{where}: direction must be a non-zero finite 3D vector; got {direction!r}") from None
    dx = d.tolist()
    if len(dx) != 3 or not all(math.isfinite(x) for x in dx) or not math.hypot(*dx) > 0:
        raise InputError(f"{where}: direction must be a non-zero finite 3D vector; got {direction!r}")
    if not (math.isfinite(length) and length >= 0):
        raise InputError(f"{where}: length must be >= 0; got {length!r}")
    face, bary = _start(mesh, start, d, where)
    if face < 0:  # a vertex: its start corner is chosen in C++
        try:
            faces, barys, travelled, boundary, end_dir, points = _core.trace_geodesic_from_vertex(
                mesh.connectivity, mesh.vertices, int(bary), d, float(length))
        except ValueError:
            raise InputError(f"{where}: vertex {int(bary)} is unreferenced") from None
    else:
        faces, barys, travelled, boundary, end_dir, points = _core.trace_geodesic(
            mesh.connectivity, mesh.vertices, face, np.ascontiguousarray(bary, dtype=np.float64), d, float(length), 0)
    points.flags.writeable = False
    path = Path._trusted(points, SurfacePoints._trusted(faces, barys), float(travelled))
    return TraceResult(path, SurfacePoint._trusted(int(faces[-1]), tuple(barys[-1].tolist())), end_dir, float(travelled),
                       bool(boundary))


def trace_geodesics(mesh: TriangleMesh, starts: Any, directions: Any, lengths: Any) -> TraceResult:
    """Many straightest geodesics in one C++ loop: ``starts`` a `SurfacePoints` batch (or face
    points), ``directions`` (k, 3), ``lengths`` (k,) or a scalar. Returns a `TraceResult` whose
    fields are per trace: ``path`` is None, ``end_point`` a `SurfacePoints`, ``end_direction``
    (k, 3), ``length`` (k,), ``hit_boundary`` (k,)."""
    where = "trace_geodesics"
    if not mesh.is_consistently_oriented:
        raise InputError(f"{where}: needs consistently oriented faces (edge {int(mesh.inconsistent_edges[0])} is not)")
    pts = as_points(mesh, starts, where, name="starts")
    if pts.is_vertex.any():
        raise InputError(f"{where}: starts must be face points (use trace_geodesic for vertex starts)")
    k = len(pts)
    d = np.ascontiguousarray(np.broadcast_to(np.asarray(directions, dtype=np.float64), (k, 3)))
    lengths = np.ascontiguousarray(np.broadcast_to(np.asarray(lengths, dtype=np.float64), (k,)))
    if not np.all(np.isfinite(d)) or np.any(np.linalg.norm(d, axis=1) == 0):
        raise InputError(f"{where}: directions must be non-zero finite 3D vectors")
    if not np.all(np.isfinite(lengths)) or np.any(lengths < 0):
        raise InputError(f"{where}: lengths must be >= 0")
    faces, bary, end_dir, travelled, boundary = _core.trace_geodesics(
        mesh.connectivity, np.ascontiguousarray(mesh.vertices), np.ascontiguousarray(pts.face, dtype=np.int32),
        np.ascontiguousarray(pts.bary), d, lengths)
    return TraceResult(None, SurfacePoints(faces, bary), end_dir, travelled, boundary.astype(bool))


def exp_map(mesh: TriangleMesh, point: Any, tangent_vectors: Any) -> np.ndarray:
    """exp_p(v) for each 3D tangent vector v (rows): the end of the straightest geodesic of length
    |v| from ``point`` in direction v, as (k, 3) positions (a zero vector maps to p)."""
    try:
        vs = np.atleast_2d(np.asarray(tangent_vectors, dtype=np.float64))
    except (TypeError, ValueError):
        raise InputError(f"exp_map: tangent_vectors must be numbers of shape (k, 3); got {tangent_vectors!r}") from None
    if vs.ndim != 2 or vs.shape[1] != 3:
        raise InputError(f"exp_map: tangent_vectors must have shape (k, 3); got {np.shape(tangent_vectors)}")
    pts = as_points(mesh, point, "exp_map", name="point")
    base = pts.positions(mesh)[0]
    out = np.tile(base, (len(vs), 1))
    norms = np.linalg.norm(vs, axis=1)
    moving = norms > 0
    if not moving.any():
        return out
    if pts.is_vertex[0]:  # each direction picks its own starting face around the vertex
        for i in np.flatnonzero(moving):
            out[i] = trace_geodesic(mesh, point, vs[i], norms[i]).path.points[-1]
        return out
    k = int(moving.sum())
    starts = SurfacePoints(np.full(k, pts.face[0]), np.tile(pts.bary[0], (k, 1)))
    ends = trace_geodesics(mesh, starts, vs[moving], norms[moving]).end_point
    out[moving] = np.einsum("kc,kcd->kd", ends.barycentric, mesh.vertices[mesh.faces[ends.faces]])
    return out
