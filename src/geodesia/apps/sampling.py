"""Farthest point sampling on surfaces (Peyré & Cohen §4.1, Table 3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..mesh import TriangleMesh
from ._solvers import make_solver, supports_max_distance

__all__ = ["SamplingResult", "farthest_point_sampling", "FarthestSampler"]


@dataclass(frozen=True, eq=False)
class SamplingResult:
    """Farthest point samples.

    Attributes
    ----------
    samples : (k,) vertex indices, in the order chosen.
    radii : (k,) covering radius ε after each sample: max over vertices of the distance to the
        samples so far (non-increasing; ε_k-separated samples, Peyré & Cohen Theorem 10).
    distance : (n,) distance to the nearest sample.
    labels : (n,) index (into ``samples``) of the nearest sample.
    """

    samples: np.ndarray
    radii: np.ndarray
    distance: np.ndarray
    labels: np.ndarray


def weighted_edge_lengths(mesh: TriangleMesh, weights: Any, where: str, name: str) -> np.ndarray:
    """Edge lengths under the conformal metric W(x)·|dx| (W per vertex, averaged on each edge)."""
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (mesh.n_vertices,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise InputError(f"{where}: {name} must be {mesh.n_vertices} positive finite weights")
    e = np.asarray(mesh.edges)
    return np.asarray(mesh.edge_lengths) * 0.5 * (w[e[:, 0]] + w[e[:, 1]])


class FarthestSampler:
    """Samples with the distance to, and label of, the nearest one; each new sample's propagation
    stops at ``max_distance`` = its current distance bound (the local update of Peyré & Cohen)."""

    def __init__(self, solver: Any, mesh: TriangleMesh):
        self.solver, self.bounded = solver, supports_max_distance(solver)
        self.referenced = np.asarray(mesh.vertex_components) >= 0
        self.samples: list[int] = []
        self.distance = np.full(mesh.n_vertices, np.inf)
        self.labels = np.full(mesh.n_vertices, -1, dtype=np.int64)

    def add(self, v: int, radius: float = np.inf) -> None:
        """Add vertex ``v``; only vertices nearer than ``radius`` to it can change."""
        if self.bounded and np.isfinite(radius):
            new = self.solver.distance(v, max_distance=radius)
        else:
            new = self.solver.distance(v)
        closer = new < self.distance
        self.distance[closer] = new[closer]
        self.labels[closer] = len(self.samples)
        self.samples.append(int(v))

    def farthest(self) -> tuple[int, float]:
        """The vertex farthest from the samples and its distance (inf: another component)."""
        unreached = np.flatnonzero(self.referenced & ~np.isfinite(self.distance))
        if len(unreached):
            return int(unreached[0]), np.inf
        reach = np.where(np.isfinite(self.distance), self.distance, -np.inf)
        far = int(np.argmax(reach))
        return far, float(reach[far])


def farthest_point_sampling(mesh: TriangleMesh, n: int | None = None, *, epsilon: float | None = None,
                            method: str = "fast_marching", seed: int | None = 0, start: int | None = None,
                            metric: Any = None) -> SamplingResult:
    """Greedy farthest point sampling until ``n`` samples or covering radius ≤ ``epsilon``.

    Each new sample x_k is the vertex farthest from the current samples; its distance field is
    only needed where it beats the current one, {x : d(x_k, x) < d(x)} ⊂ {d(x_k, x) < ε_k}, so the
    propagation stops at max_distance = ε_k and later samples are cheap.

    Parameters
    ----------
    metric : (n_vertices,) positive weights W(x), optional
        Sample densely where W is large: edge lengths are scaled by the mean W of their ends (a
        conformal change of metric; graph, fast_marching and virtual_source support it).
    seed, start : the first sample is ``start`` or a random vertex of the largest component.
    """
    where = "farthest_point_sampling"
    if n is None and epsilon is None:
        raise InputError(f"{where}: give n (a number of samples) or epsilon (a covering radius)")
    if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1):
        raise InputError(f"{where}: n must be an integer >= 1; got {n!r}")
    if epsilon is not None and not (np.isfinite(epsilon) and epsilon > 0):
        raise InputError(f"{where}: epsilon must be > 0; got {epsilon!r}")
    options = {} if metric is None else {"edge_lengths": weighted_edge_lengths(mesh, metric, where, "metric")}
    labels_of = np.asarray(mesh.vertex_components)
    if start is None:
        largest = int(np.argmax(np.bincount(labels_of[labels_of >= 0])))
        start = int(np.random.default_rng(seed).choice(np.flatnonzero(labels_of == largest)))
    elif not 0 <= int(start) < mesh.n_vertices or labels_of[int(start)] < 0:
        raise InputError(f"{where}: start={start} is not a referenced vertex")
    sampler = FarthestSampler(make_solver(mesh, method, where, **options), mesh)
    sampler.add(int(start))
    radii = []
    limit = n if n is not None else mesh.n_vertices
    while True:
        far, radius = sampler.farthest()
        radii.append(radius)
        if len(sampler.samples) >= limit or (epsilon is not None and radius <= epsilon) or radius <= 0:
            break
        sampler.add(far, radius)
    samples, dist, labels = sampler.samples, sampler.distance, sampler.labels
    out = SamplingResult(np.array(samples, dtype=np.int64), np.array(radii), dist, labels)
    for a in (out.samples, out.radii, out.distance, out.labels):
        a.flags.writeable = False
    return out
