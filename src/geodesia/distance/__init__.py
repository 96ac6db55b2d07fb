"""Distance methods, one module each, and the one-off `distance` function."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..mesh import TriangleMesh
import inspect

from .exact import ExactSolver
from .fast_marching import FastMarchingSolver
from .graph import GraphSolver
from .heat import HeatSolver
from .regularized import RegularizedSolver
from .virtual_source import VirtualSourceSolver

__all__ = ["distance", "ExactSolver", "GraphSolver", "HeatSolver", "FastMarchingSolver", "VirtualSourceSolver", "RegularizedSolver", "SOLVERS"]

# method name -> solver class; each later method family registers itself here.
SOLVERS: dict[str, type] = {"graph": GraphSolver, "heat": HeatSolver, "fast_marching": FastMarchingSolver,
                           "virtual_source": VirtualSourceSolver, "exact": ExactSolver,
                           "regularized": RegularizedSolver}


def distance(mesh: TriangleMesh, sources: Any, method: str = "graph", **options: Any) -> np.ndarray:
    """Geodesic distance from ``sources`` to every vertex of ``mesh``.

    Exactly ``SOLVERS[method](mesh, **solver_options).distance(sources, **query_options)``.

    Parameters
    ----------
    mesh : TriangleMesh
    sources : int, sequence of int, SurfacePoint, SurfacePoints, or a list mixing them
    method : str
        One of ``sorted(geodesia.distance.SOLVERS)``.
    **options
        ``max_distance`` and ``targets`` go to the query; the rest to the solver's constructor.

    Returns
    -------
    (n_vertices,) float64; ``inf`` where unreachable.
    """
    if method not in SOLVERS:
        raise InputError(f"distance: unknown method {method!r}; available: {', '.join(sorted(SOLVERS))}")
    solver_class = SOLVERS[method]
    query_keys = set(inspect.signature(solver_class.distance).parameters) - {"self", "sources"}
    ctor_keys = set(inspect.signature(solver_class.__init__).parameters) - {"self", "mesh"}
    unknown = set(options) - query_keys - ctor_keys
    if unknown:
        raise InputError(f"distance: method {method!r} takes no option {', '.join(sorted(unknown))}; "
                         f"options: {', '.join(sorted(query_keys | ctor_keys)) or 'none'}")
    query = {k: v for k, v in options.items() if k in query_keys}
    ctor = {k: v for k, v in options.items() if k in ctor_keys}
    return solver_class(mesh, **ctor).distance(sources, **query)
