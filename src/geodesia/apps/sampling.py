"""Farthest point sampling on surfaces (Peyré & Cohen §4.1, Table 3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..mesh import TriangleMesh
from ._solvers import make_solver, supports_max_distance

__all__ = ["SamplingResult", "farthest_point_sampling"]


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
    options = {}
    if metric is not None:
        w = np.asarray(metric, dtype=np.float64)
        if w.shape != (mesh.n_vertices,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise InputError(f"{where}: metric must be {mesh.n_vertices} positive finite weights")
        e = np.asarray(mesh.edges)
        options["edge_lengths"] = np.asarray(mesh.edge_lengths) * 0.5 * (w[e[:, 0]] + w[e[:, 1]])
    solver = make_solver(mesh, method, where, **options)
    bounded = supports_max_distance(solver)
    labels_of = np.asarray(mesh.vertex_components)
    if start is None:
        largest = int(np.argmax(np.bincount(labels_of[labels_of >= 0])))
        start = int(np.random.default_rng(seed).choice(np.flatnonzero(labels_of == largest)))
    elif not 0 <= int(start) < mesh.n_vertices or labels_of[int(start)] < 0:
        raise InputError(f"{where}: start={start} is not a referenced vertex")
    samples = [int(start)]
    dist = solver.distance(samples[0]).copy()
    labels = np.where(np.isfinite(dist), 0, -1)
    radii = []
    limit = n if n is not None else mesh.n_vertices
    referenced = labels_of >= 0
    while True:
        unreached = np.flatnonzero(referenced & ~np.isfinite(dist))
        if len(unreached):  # another component: its vertices are infinitely far
            far, radius = int(unreached[0]), np.inf
        else:
            reach = np.where(np.isfinite(dist), dist, -np.inf)
            far = int(np.argmax(reach))
            radius = float(reach[far])
        radii.append(radius)
        if len(samples) >= limit or (epsilon is not None and radius <= epsilon) or radius <= 0:
            break
        new = solver.distance(far, max_distance=radius) if bounded and np.isfinite(radius) else solver.distance(far)
        closer = new < dist
        dist[closer] = new[closer]
        labels[closer] = len(samples)
        samples.append(far)
    out = SamplingResult(np.array(samples, dtype=np.int64), np.array(radii), dist, labels)
    for a in (out.samples, out.radii, out.distance, out.labels):
        a.flags.writeable = False
    return out
