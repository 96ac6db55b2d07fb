"""Geodesic Delaunay meshing of a planar domain under a Riemannian metric (Peyré & Cohen §4.3,
Figs. 22–24): farthest point samples and Voronoi cells from grid Fast Marching, then the dual."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..apps.remesh import RemeshResult, remesh_from_sampler
from ..apps.sampling import FarthestSampler
from ..errors import InputError
from ..mesh import TriangleMesh
from .marching import distance as grid_distance

__all__ = ["geodesic_mesh"]


class _GridSolver:
    """Distances from a grid node, as a surface solver would give them from a vertex."""

    def __init__(self, shape: tuple[int, int], spacing: Any, metric: Any, cost: Any):
        self.shape, self.spacing, self.metric, self.cost = shape, spacing, metric, cost

    def distance(self, vertex: int, max_distance: float | None = None) -> np.ndarray:
        seed = np.array([np.unravel_index(int(vertex), self.shape)], dtype=np.float64)
        u = grid_distance(seed, self.shape, self.spacing, metric=self.metric, cost=self.cost,
                          max_distance=max_distance)
        return np.asarray(u, dtype=np.float64).reshape(-1)


def geodesic_mesh(shape: Sequence[int], n: int, *, spacing: Any = 1.0, metric: Any = None, cost: Any = None,
                  seed: int = 0, max_added: int | None = None) -> RemeshResult:
    """A triangle mesh of the rectangle ``shape`` (grid nodes, 2D) whose ``n`` (or a few more)
    vertices are evenly spread for the metric: ``metric`` H(x) (2 × 2 or per-node SPD tensors,
    anisotropic: triangles stretch along the metric's short directions) or an isotropic ``cost``
    W(x) (dense where W is large).

    The algorithm is `gd.geodesic_remesh`'s on the grid's triangulation (nodes as vertices, each
    cell split in two), with grid Fast Marching (`gd.grid.distance`) as the distance: farthest
    point samples, Voronoi cells checked for the closed-ball property (samples added where they
    fail; boundary cells get boundary samples, so the square's sides are kept), one triangle per
    grid triangle whose corners lie in three cells. No Euclidean Delaunay flips (they would undo
    the anisotropy). Vertices are grid nodes, in physical coordinates (index × spacing).
    """
    where = "grid.geodesic_mesh"
    shape = tuple(int(s) for s in shape)
    if len(shape) != 2 or min(shape) < 2:
        raise InputError(f"{where}: shape must be 2D with at least 2 nodes per axis; got {shape}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 4 <= n <= shape[0] * shape[1]:
        raise InputError(f"{where}: n must be an integer in [4, {shape[0] * shape[1]}]; got {n!r}")
    h = np.broadcast_to(np.asarray(spacing, dtype=np.float64), (2,))
    i, j = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    vertices = np.stack([i.ravel() * h[0], j.ravel() * h[1], np.zeros(i.size)], 1)
    node = np.arange(i.size).reshape(shape)
    a, b, c, d = node[:-1, :-1].ravel(), node[1:, :-1].ravel(), node[1:, 1:].ravel(), node[:-1, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    domain = TriangleMesh(vertices, faces)
    sampler = FarthestSampler(_GridSolver(shape, spacing, metric, cost), domain)
    return remesh_from_sampler(domain, sampler, int(n), seed=seed, max_added=max_added, delaunay_flips=False,
                               where=where)
