"""Geodesic paths between two surface points."""

from __future__ import annotations

from typing import Any

from ..distance.graph import GraphSolver
from ..errors import InputError
from ..mesh import TriangleMesh
from ..results import Path

__all__ = ["geodesic_path", "PATH_METHODS"]

# method name -> function(mesh, source, target) -> Path; later method families register here.
PATH_METHODS = {"graph": lambda mesh, source, target: GraphSolver(mesh).path(source, target)}


def geodesic_path(mesh: TriangleMesh, source: Any, target: Any, method: str = "graph") -> Path:
    """A shortest path from ``source`` to ``target`` (vertex indices or `SurfacePoint`s).

    ``method="graph"`` gives the shortest edge path (Dijkstra), an upper bound of the geodesic.
    """
    if not isinstance(mesh, TriangleMesh):
        raise InputError(f"geodesic_path: mesh must be a TriangleMesh; got {type(mesh).__name__}")
    if method not in PATH_METHODS:
        raise InputError(f"geodesic_path: unknown method {method!r}; available: {', '.join(sorted(PATH_METHODS))}")
    return PATH_METHODS[method](mesh, source, target)
