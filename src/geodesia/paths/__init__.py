"""Geodesic paths between two surface points."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..distance.exact import ExactSolver
from ..distance.fast_marching import FastMarchingSolver
from ..distance.graph import GraphSolver
from ..distance.heat import HeatSolver
from ..errors import InputError
from ..mesh import TriangleMesh
from ..results import Path
from .backtrace import backtrace_path
from .correction import correct_path
from .flip import FlipGeodesicSolver, edge_path_along, flip_geodesic
from .straightest import exp_map, trace_geodesic, trace_geodesics

__all__ = ["geodesic_path", "backtrace_path", "trace_geodesic", "trace_geodesics", "exp_map", "FlipGeodesicSolver",
           "flip_geodesic", "edge_path_along", "correct_path", "PATH_METHODS"]


def _traced(solver_class):
    """A path method that back-traces the solver's distance field from the target."""

    def method(mesh: TriangleMesh, source: Any, target: Any) -> Path:
        return backtrace_path(mesh, solver_class(mesh).distance(source), target, source)

    return method


# method name -> function(mesh, source, target) -> Path; later method families register here.
PATH_METHODS = {
    "graph": lambda mesh, source, target: GraphSolver(mesh).path(source, target),
    "fast_marching": _traced(FastMarchingSolver),
    "heat": _traced(HeatSolver),
    "exact": lambda mesh, source, target: _exact_path(mesh, source, target),
    "flip": lambda mesh, source, target: _flip_path(mesh, source, target),
    "correction": lambda mesh, source, target: correct_path(mesh, _traced(FastMarchingSolver)(mesh, source, target)),
}


def _exact_path(mesh: TriangleMesh, source: Any, target: Any) -> Path:
    """The exact polyline: a propagation that stops once the target's corners are final."""
    solver = ExactSolver(mesh)
    solver.distance(source, targets=target)  # a face-point target waits for its three corners
    return solver.path_to(target)


def _vertex(mesh: TriangleMesh, v: Any, name: str) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise InputError(f"geodesic_path(method='flip'): {name} must be a vertex index; got {v!r}")
    if not 0 <= int(v) < mesh.n_vertices:
        raise InputError(f"geodesic_path: {name} vertex {int(v)} is out of range [0, {mesh.n_vertices})")
    return int(v)


def _flip_path(mesh: TriangleMesh, source: Any, target: Any) -> Path:
    """FlipOut started from the exact path's strip: the globally shortest geodesic, as intrinsic edges."""
    s, t = _vertex(mesh, source, "source"), _vertex(mesh, target, "target")
    if s == t:
        return GraphSolver(mesh).path(s, t)
    return FlipGeodesicSolver(mesh).path(s, t, start="exact")


def geodesic_path(mesh: TriangleMesh, source: Any, target: Any, method: str = "graph") -> Path:
    """A shortest path from ``source`` to ``target`` (vertex indices or `SurfacePoint`s).

    ``method="graph"``: the shortest edge path (Dijkstra), an upper bound of the geodesic.
    ``"fast_marching"`` / ``"heat"``: the distance field from ``source`` back-traced from
    ``target`` (`backtrace_path`), crossing faces.
    ``"flip"``: FlipOut (`FlipGeodesicSolver.path` with ``start="exact"``; vertex endpoints): the
    exact path's strip shortened by edge flips, so the globally shortest geodesic.
    ``"correction"``: the fast-marching back-trace corrected by `correct_path` (Martínez, Velho
    & Carvalho): a locally shortest path near the fast-marching one, any surface-point endpoints.
    ``"exact"``: the exact shortest polyline (`ExactSolver.path_to`): straight in the unfolding
    of every face strip, bending only at saddle or boundary vertices; its length is the exact
    distance (to round-off) for a vertex target.
    """
    if not isinstance(mesh, TriangleMesh):
        raise InputError(f"geodesic_path: mesh must be a TriangleMesh; got {type(mesh).__name__}")
    if method not in PATH_METHODS:
        raise InputError(f"geodesic_path: unknown method {method!r}; available: {', '.join(sorted(PATH_METHODS))}")
    return PATH_METHODS[method](mesh, source, target)
