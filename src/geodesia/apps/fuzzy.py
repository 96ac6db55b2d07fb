"""Fuzzy geodesics (Sun, Chen & Funkhouser, "Fuzzy geodesics and consistent sparse correspondences
for deformable shapes", SGP 2010): a smooth indicator of the geodesic between two points."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..mesh import TriangleMesh
from ..points import as_points
from ._solvers import make_solver

__all__ = ["fuzzy_geodesic", "fuzzy_intersection"]


def fuzzy_geodesic(mesh: TriangleMesh, p: Any, q: Any, sigma: float, *, method: str = "fast_marching",
                   **options: Any) -> np.ndarray:
    """G(x) = exp(−|d(p, x) + d(x, q) − d(p, q)| / σ): 1 on the geodesic from p to q, decaying away.

    σ sets the width (in mesh units). d(p, q) is read from the field of p at q. Two solves.
    """
    where = "fuzzy_geodesic"
    if not (np.isfinite(sigma) and sigma > 0):
        raise InputError(f"{where}: sigma must be > 0; got {sigma!r}")
    solver = make_solver(mesh, method, where, **options)
    dp, dq = solver.distance(p), solver.distance(q)
    target = as_points(mesh, q, where, name="q")
    dpq = float(target.vertex[0] >= 0 and dp[target.vertex[0]] or
                np.min(dp[mesh.faces[target.face[0]]] + dq[mesh.faces[target.face[0]]]))
    if target.vertex[0] >= 0:
        dpq = float(dp[target.vertex[0]])
    excess = np.abs(dp + dq - dpq)
    return np.where(np.isfinite(excess), np.exp(-excess / sigma), 0.0)


def fuzzy_intersection(*fields: Any) -> np.ndarray:
    """Pointwise product of fuzzy geodesics: high only where all of them are ("intersections")."""
    if not fields:
        raise InputError("fuzzy_intersection: give at least one field")
    out = np.ones_like(np.asarray(fields[0], dtype=np.float64))
    for f in fields:
        out = out * np.asarray(f, dtype=np.float64)
    return out
