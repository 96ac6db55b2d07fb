"""Choosing and building a distance solver by method name, for the applications."""

from __future__ import annotations

from typing import Any

from ..errors import InputError
from ..mesh import TriangleMesh


def make_solver(mesh: TriangleMesh, method: str, where: str, **options: Any):
    from ..distance import SOLVERS

    if method not in SOLVERS:
        raise InputError(f"{where}: unknown method {method!r}; available: {', '.join(sorted(SOLVERS))}")
    return SOLVERS[method](mesh, **options)


def supports_max_distance(solver) -> bool:
    import inspect

    return "max_distance" in inspect.signature(solver.distance).parameters
