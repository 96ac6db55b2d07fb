"""Geodesic paths by back-tracing a distance field (gradient descent on the surface).

From the target, follow −∇d of the piecewise-linear field d face by face, crossing edges exactly,
sliding along edges and through vertices where the field asks for it, until a source is reached.
Works with any field: fast marching, heat, exact, or a user's array.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from ..errors import InputError, SolverError
from ..mesh import TriangleMesh
from ..points import SurfacePoints, as_points
from ..results import Path

__all__ = ["backtrace_path"]


def backtrace_path(mesh: TriangleMesh, field: Any, target: Any, sources: Any) -> Path:
    """The descent path of ``field`` from ``target`` down to ``sources``, as a `Path` from source to target.

    Parameters
    ----------
    field : (n_vertices,) distance-like values, finite along the way (inf elsewhere is fine).
    target : one vertex or `SurfacePoint`.
    sources : the sources the field was computed from (vertices and/or face points).

    Notes
    -----
    Kimmel & Sethian 1998 back-tracking; cost O(path length in faces). The path is as accurate
    as the field: exact fields give near-exact paths, graph fields zig-zag.
    """
    where = "backtrace_path"
    f = np.asarray(field, dtype=np.float64)
    if f.shape != (mesh.n_vertices,):
        raise InputError(f"{where}: field must have shape ({mesh.n_vertices},); got {f.shape}")
    if np.isnan(f).any():
        raise InputError(f"{where}: field holds NaN at vertex {int(np.flatnonzero(np.isnan(f))[0])}")
    dst = as_points(mesh, target, where, name="target")
    src = as_points(mesh, sources, where)
    if len(dst) != 1:
        raise InputError(f"{where}: give one target; got {len(dst)}")
    start = dst.as_surface_points(mesh)
    corner_values = f[mesh.faces[start.faces[0]]]
    if not np.all(np.isfinite(corner_values[start.barycentric[0] > 0])):
        raise InputError(f"{where}: the target is not reached by the field (distance inf)")
    source_vertex = np.zeros(mesh.n_vertices, dtype=np.uint8)
    source_vertex[src.vertex[src.is_vertex]] = 1
    faces, bary, reached = _core.backtrace(
        mesh.connectivity, np.ascontiguousarray(mesh.vertices), np.ascontiguousarray(f), int(start.faces[0]),
        np.ascontiguousarray(start.barycentric[0]), source_vertex,
        np.ascontiguousarray(src.face[~src.is_vertex], dtype=np.int32), np.ascontiguousarray(src.bary[~src.is_vertex]),
        0)
    if not reached:
        raise SolverError(f"{where}: the descent stopped in a local minimum of the field before reaching a source")
    return Path.on_surface(mesh, SurfacePoints(faces[::-1], bary[::-1]))
