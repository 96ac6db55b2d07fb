"""Fast Marching on regular 2D/3D grids and images (Peyré & Cohen §1–2; Sethian 1996).

Solves |∇U| = W(x) in physical units (index × spacing): U is the minimal-path (travel-time)
distance from the seeds for the cost W = 1/speed. Seeds are points in index coordinates (row,
column[, slice]), fractional allowed: nodes within 3 cells of a seed get exact values, so
point sources are not rounded to the grid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from .. import _core
from .._memory import require_memory
from ..errors import InputError

__all__ = ["GridResult", "propagate", "distance"]


@dataclass(frozen=True, eq=False)
class GridResult:
    """``distance`` and ``labels`` (index of the nearest seed) arrays of the grid's shape;
    ``accepted``: nodes accepted; ``fallbacks``: nodes where the second-order solve fell back."""

    distance: np.ndarray
    labels: np.ndarray
    accepted: int
    fallbacks: int


def _normalise(seeds: Any, shape: Sequence[int], spacing: Any, cost: Any, speed: Any, mask: Any, where: str):
    shape = tuple(int(s) for s in np.atleast_1d(shape))
    if len(shape) not in (2, 3) or any(s < 1 for s in shape):
        raise InputError(f"{where}: shape must have 2 or 3 positive entries; got {shape}")
    dim = len(shape)
    # Per node: distance, label, state, heap slot and the cost (about 40 bytes) before allocating.
    require_memory(40.0 * float(np.prod(np.array(shape, dtype=np.float64))), where, f"a {shape} grid",
                   "use a coarser grid or a mask-cropped region")
    sp = np.broadcast_to(np.asarray(spacing, dtype=np.float64), (dim,)).copy()
    if not np.all(np.isfinite(sp)) or np.any(sp <= 0):
        raise InputError(f"{where}: spacing must be positive; got {sp.tolist()}")
    pts = np.asarray(seeds, dtype=np.float64)
    if pts.ndim == 1:
        pts = pts[None, :]
    if pts.ndim != 2 or pts.shape[1] != dim or len(pts) == 0:
        raise InputError(f"{where}: seeds must be points of shape (k, {dim}); got {np.shape(seeds)}")
    for i, p in enumerate(pts):
        if not np.all(np.isfinite(p)) or np.any(p < -0.5) or np.any(p > np.array(shape) - 0.5):
            raise InputError(f"{where}: seeds[{i}]={p.tolist()} is outside the grid of shape {shape}")
    if cost is not None and speed is not None:
        raise InputError(f"{where}: give cost or speed, not both")
    w = None
    if speed is not None:
        s = np.asarray(speed, dtype=np.float64)
        if s.shape != shape or not np.all(np.isfinite(s)) or np.any(s <= 0):
            raise InputError(f"{where}: speed must be a positive finite array of shape {shape}")
        w = 1.0 / s
    elif cost is not None:
        w = np.asarray(cost, dtype=np.float64)
        if w.shape != shape or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise InputError(f"{where}: cost must be a positive finite array of shape {shape}")
    m = None
    if mask is not None:
        m = np.asarray(mask)
        if m.shape != shape:
            raise InputError(f"{where}: mask must have shape {shape}; got {m.shape}")
        m = m.astype(bool)
    return shape, sp, pts, w, m


def check_metric(metric: Any, shape: tuple, where: str) -> np.ndarray:
    """The metric as a float array of shape (d, d) or (*shape, d, d): finite, symmetric and
    positive definite everywhere, else an InputError naming the first bad node."""
    d = len(shape)
    H = np.asarray(metric, dtype=np.float64)
    if H.shape not in ((d, d), tuple(shape) + (d, d)):
        raise InputError(f"{where}: metric must have shape {(d, d)} or {tuple(shape) + (d, d)}; got {H.shape}")
    # One C++ pass (the strided numpy checks took 8 ms at 512², a twentieth of the march); the
    # scale for symmetry is the diagonal's, as in the core, which checks again per node.
    kind, node = _core.first_bad_tensor(np.ascontiguousarray(H.reshape(-1)), d)
    if kind == 1:
        raise InputError(f"{where}: metric tensors must be finite and symmetric")
    if kind == 2:
        raise InputError(f"{where}: metric at node {node} is not positive definite")
    return H


def _metric_for_core(metric: Any, shape: tuple, where: str) -> np.ndarray:
    H = check_metric(metric, shape, where)
    d = len(shape)
    if H.ndim > 2:  # per-node stencils, weights, steps and reverse stencils: about 160 bytes a node in 3D
        require_memory((75.0 if d == 2 else 160.0) * float(np.prod(shape)), where, f"a {shape} metric field",
                       "use a constant metric, a coarser grid or a cropped region")
    return np.ascontiguousarray(H.ravel())


def propagate(seeds: Any, shape: Sequence[int], spacing: Any = 1.0, *, cost: Any = None, speed: Any = None,
              metric: Any = None, mask: Any = None, order: int = 2, targets: Any = None,
              max_distance: float | None = None, seed_radius: float = 3.0, heuristic: Any = False,
              factored: bool = False) -> GridResult:
    """Distances and nearest-seed labels on the grid (see `distance`); ``accepted`` counts the
    nodes the front computed."""
    dist, labels, accepted, fallbacks = _march(seeds, shape, spacing, cost, speed, metric, mask, order, targets,
                                               max_distance, seed_radius, heuristic, factored, "grid.propagate")
    return GridResult(dist, labels.astype(np.int64), accepted, fallbacks)


def _march(seeds, shape, spacing, cost, speed, metric, mask, order, targets, max_distance, seed_radius, heuristic,
           factored, where):
    """(distance, int32 labels, accepted, fallbacks) arrays of the grid's shape, from the core."""
    shape, sp, pts, w, m = _normalise(seeds, shape, spacing, cost, speed, mask, where)
    if metric is not None and w is not None:
        raise InputError(f"{where}: give a metric or a cost/speed, not both")
    if order not in (1, 2):
        raise InputError(f"{where}: order must be 1 or 2; got {order!r}")
    limit = np.inf if max_distance is None else float(max_distance)
    if not limit >= 0:
        raise InputError(f"{where}: max_distance must be >= 0; got {max_distance!r}")
    tgt = np.zeros(0, np.int64)
    if targets is not None:
        t = np.rint(np.atleast_2d(np.asarray(targets, dtype=np.float64))).astype(np.int64)
        if t.shape[1] != len(shape) or np.any(t < 0) or np.any(t >= np.array(shape)):
            raise InputError(f"{where}: targets must be index points inside the grid of shape {shape}")
        tgt = np.ravel_multi_index(t.T, shape).astype(np.int64)
    weight = 1.0 if heuristic is True else 0.0 if heuristic is False or heuristic is None else heuristic
    if not (isinstance(weight, (int, float, np.floating)) and 0 <= float(weight) <= 1):
        raise InputError(f"{where}: heuristic must be True/False or a weight in [0, 1]; got {heuristic!r}")
    weight = float(weight)
    if weight and (len(tgt) != 1 or metric is not None):
        raise InputError(f"{where}: heuristic needs exactly one target point and an isotropic cost")
    if factored and metric is not None:
        raise InputError(f"{where}: factored=True is for isotropic costs (not with a metric)")
    if metric is not None:  # Riemannian: the Selling-stencil scheme (first order, monotone)
        H = _metric_for_core(metric, shape, where)
        dist, labels, accepted, _, _ = _core.anisotropic_grid_fast_marching(
            np.array(shape, np.int64), sp, np.ascontiguousarray(pts), np.arange(len(pts), dtype=np.int32), H,
            np.zeros(0, np.uint8) if m is None else np.ascontiguousarray(m.ravel().astype(np.uint8)),
            float(seed_radius), limit, tgt)
        return dist.reshape(shape), labels.reshape(shape), int(accepted), 0
    dist, labels, accepted, fallbacks = _core.grid_fast_marching(
        np.array(shape, np.int64), sp, np.ascontiguousarray(pts), np.arange(len(pts), dtype=np.int32),
        np.zeros(0) if w is None else np.ascontiguousarray(w.ravel()),
        np.zeros(0, np.uint8) if m is None else np.ascontiguousarray(m.ravel().astype(np.uint8)),
        int(order), float(seed_radius), limit, tgt, weight, bool(factored))
    return dist.reshape(shape), labels.reshape(shape), int(accepted), int(fallbacks)


def distance(seeds: Any, shape: Sequence[int], spacing: Any = 1.0, *, cost: Any = None, speed: Any = None,
             metric: Any = None, mask: Any = None, order: int = 2, targets: Any = None,
             max_distance: float | None = None, seed_radius: float = 3.0, heuristic: Any = False,
             factored: bool = False) -> np.ndarray:
    """Minimal-path distance U on a 2D/3D grid from point ``seeds`` (k, d) in index coordinates.

    Parameters
    ----------
    shape : the grid's shape (rows, columns[, slices]); ``spacing``: scalar or per-axis.
    cost : W(x) > 0 per node (|∇U| = W), or ``speed`` = 1/W; default W = 1 (Euclidean distance).
    metric : a Riemannian metric H(x), (d, d) or (*shape, d, d) SPD tensors (2D or 3D): lengths
        are √(vᵀHv). Solved with Mirebeau's Selling-stencil scheme (3 offsets in 2D, 6 in 3D;
        monotone and causal for any anisotropy; the mesh triangle update is not); first order;
        ``order`` is ignored.
    mask : True where the grid is blocked (obstacles: never crossed, distance inf).
    order : 1 (monotone upwind) or 2 (Sethian's second-order upwind, computed when a node is
        accepted, falling back to first order where it would break causality).
    targets : index points: stop once they are reached (other nodes may be inf).
    heuristic : with one target, heuristic (A*) propagation (Peyré & Cohen §3.2): nodes are
        accepted by U + λ·W_min·|x − target|, λ = the weight (True: 1), a lower bound of the path
        through them, so the front grows towards the target. The Eikonal update needs supports on
        both sides, which a thin front lacks, so λ trades nodes for accuracy; uniform cost on
        400²: λ = 1 computes 29 % of the nodes with U(target) 8 % high, λ = 0.8 48 % / 1.4 %,
        λ = 0.6 71 % / 3e-4 (the Dijkstra-like mesh version does not have this problem).
    max_distance : nodes beyond it are inf.
    seed_radius : nodes within this many cells of a seed, and visible from it past obstacles,
        get the straight distance (W averaged between the seed and the node): a point source is
        not rounded to the grid, and the larger radius cuts the point-source error of the scheme.

    Notes
    -----
    O(N log N) in C++ without the GIL; first-order nodes are monotone and causal (no negative
    discriminants: the causal sorted solve only adds upwind terms). Returns an array of ``shape``.
    factored : source factoring (Fomel, Luo & Zhao 2009): solve for τ = U / T0, T0 the straight
        distance to the node's seed, so the point source's singularity leaves the unknown —
        exact for a constant cost, and the scheme's order elsewhere. Isotropic costs only.
    """
    return _march(seeds, shape, spacing, cost, speed, metric, mask, order, targets, max_distance, seed_radius,
                  heuristic, factored, "grid.distance")[0]  # no int64 copy of labels nobody reads
