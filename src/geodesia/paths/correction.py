"""Martínez–Velho–Carvalho iterative path correction ("Computing geodesics on triangular meshes",
Computers & Graphics 2005)."""

from __future__ import annotations

import weakref

import numpy as np

from ..errors import InputError
from ..mesh import TriangleMesh
from ..points import SurfacePoints
from ..results import Path, ShortenedPath
from .flip import signpost_core

__all__ = ["correct_path"]


# One unflipped triangulation per mesh serves every correct_path call (the mesh is immutable).
_CORES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _cached_core(mesh: TriangleMesh, where: str):
    if mesh not in _CORES:
        _CORES[mesh] = signpost_core(mesh, where)
    return _CORES[mesh]


def correct_path(mesh: TriangleMesh, path: Path, *, angle_tolerance: float = 1e-9,
                 max_passes: int = 0) -> ShortenedPath:
    """Shorten any surface path (graph, heat, fast-marching back-trace, …) to a locally shortest one.

    Consecutive points of ``path`` must share a face (every geodesia path does). In passes: each
    run of edge points between two fixed points is laid out as its unfolded strip of faces and
    moved onto the straight line between them (a point whose line leaves the strip snaps to that
    vertex); each path vertex whose smaller side angle is < π is released, the path re-routed
    across that side's unfolded fan. Euclidean vertices (2π) are always crossed, spherical ones
    (cones, < 2π) always left, hyperbolic ones (saddles, > 2π) kept only when both sides are ≥ π.
    Every move shortens the path, so it stops at a locally shortest path in the start's class:
    the exact geodesic when the start lies near it. The mesh is never changed.

    Returns a `ShortenedPath` (``vertices``: the mesh vertices it still bends at; ``iterations``:
    passes). Needs a manifold, consistently oriented mesh without zero-area faces; the mesh's
    triangulation is built on the first call and reused.
    """
    where = "correct_path"
    if not isinstance(mesh, TriangleMesh):
        raise InputError(f"{where}: mesh must be a TriangleMesh; got {type(mesh).__name__}")
    if not isinstance(path, Path):
        raise InputError(f"{where}: path must be a geodesia Path; got {type(path).__name__}")
    if len(path.points) < 2:
        raise InputError(f"{where}: the path needs at least two points")
    if not (np.isfinite(angle_tolerance) and 0 <= angle_tolerance < np.pi):
        raise InputError(f"{where}: angle_tolerance must be in [0, pi); got {angle_tolerance!r}")
    core = _cached_core(mesh, where)
    sp = path.surface_points
    faces = np.ascontiguousarray(sp.faces, dtype=np.int32)
    if faces.min() < 0 or faces.max() >= mesh.n_faces:
        raise InputError(f"{where}: the path's faces are out of range for this mesh")
    try:
        f, b, vertices, length, bend, passes = core.correct(
            faces, np.ascontiguousarray(sp.barycentric, dtype=np.float64), float(angle_tolerance), int(max_passes))
    except ValueError as exc:
        raise InputError(f"{where}: {exc}") from None
    out = SurfacePoints(f, b)
    points = np.einsum("kc,kcd->kd", b, mesh.vertices[mesh.faces[f]])
    points.flags.writeable = False
    vertices = np.asarray(vertices, dtype=np.int64)
    vertices.flags.writeable = False
    return ShortenedPath(points=points, surface_points=out, length=float(length), closed=False,
                         vertices=vertices, max_bend=float(bend), iterations=int(passes))
