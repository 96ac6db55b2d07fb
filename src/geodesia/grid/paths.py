"""Minimal paths on grids by gradient descent of U (Peyré & Cohen, Theorem 2)."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.ndimage import map_coordinates

from ..errors import InputError, SolverError
from .marching import check_metric

__all__ = ["geodesic_path"]


def geodesic_path(U: Any, start: Any, spacing: Any = 1.0, *, metric: Any = None, step: float = 0.25,
                  tolerance: float | None = None, max_steps: int | None = None) -> np.ndarray:
    """The minimal path from ``start`` (index coordinates) down to the seeds of U, as (k, d) points.

    Integrates γ' = −H⁻¹∇U/‖H⁻¹∇U‖ (Theorem 2 of Peyré & Cohen; H = identity unless ``metric``,
    the (d, d) or (*shape, d, d) tensors U was computed with, is given) by Heun's method,
    ``step`` cells per step, with the gradient from centred differences of U interpolated
    bilinearly (trilinearly); non-finite U (obstacles, unreached) is replaced by a large value
    so the path never enters it. Stops within ``tolerance`` (default one step) of a minimum of
    U, which the returned path ends on.
    """
    u = np.asarray(U, dtype=np.float64)
    if u.ndim not in (2, 3):
        raise InputError(f"grid.geodesic_path: U must be 2D or 3D; got {u.ndim}D")
    p = np.asarray(start, dtype=np.float64).reshape(-1)
    if p.shape != (u.ndim,) or np.any(p < 0) or np.any(p > np.array(u.shape) - 1):
        raise InputError(f"grid.geodesic_path: start must be a point inside the grid; got {p.tolist()}")
    sp = np.broadcast_to(np.asarray(spacing, dtype=np.float64), (u.ndim,))
    finite = np.isfinite(u)
    if not finite.any():
        raise InputError("grid.geodesic_path: U has no finite value")
    big = 10 * np.max(u[finite]) + 1
    filled = np.where(finite, u, big)
    grads = [g / s for g, s in zip(np.gradient(filled), sp)]
    inverse = _inverse_metric(metric, u.shape)

    def direction(q):
        g = np.array([map_coordinates(gk, q[:, None], order=1, mode="nearest")[0] for gk in grads])
        if inverse is not None:  # the Riemannian gradient H⁻¹∇U (physical), interpolated H⁻¹
            Hi = inverse if inverse.ndim == 2 else np.array(
                [[map_coordinates(inverse[..., a, b], q[:, None], order=1, mode="nearest")[0]
                  for b in range(u.ndim)] for a in range(u.ndim)])
            g = Hi @ g
        g = g / sp  # physical velocity → index units
        n = np.linalg.norm(g)
        return -g / n if n > 0 else None
    value = lambda q: map_coordinates(filled, q[:, None], order=1, mode="nearest")[0]  # noqa: E731
    if not np.isfinite(value(p)) or value(p) >= big:
        raise InputError("grid.geodesic_path: start is not reached by U")
    tol = step if tolerance is None else float(tolerance)
    limit = max_steps or int(20 * sum(u.shape) / step)
    path = [p.copy()]
    lo, hi = np.zeros(u.ndim), np.array(u.shape) - 1.0
    floor = np.min(filled)
    near = np.inf  # the U still to descend when a seed is within `tol` cells, at the local rate
    offsets = np.array([o for o in np.ndindex(*(3,) * u.ndim) if any(c != 1 for c in o)], dtype=np.float64) - 1
    for _ in range(limit):
        d1 = direction(p)
        if d1 is None:
            break
        mid = np.clip(p + step * d1, lo, hi)
        d2 = direction(mid)
        # Heun's step; in a narrow valley of U (a thin tube) it can overshoot, so fall back to
        # shorter Euler steps before deciding that the descent has ended.
        trials = [p + step * (d1 + (d2 if d2 is not None else d1)) / 2] + [p + h * step * d1 for h in (1, 0.5, 0.25)]
        # Last resort where the interpolated gradient misleads (the closed end of a tube, with a
        # costly region beyond): the lowest neighbouring node.
        trials.append(np.rint(p) + offsets[np.argmin([value(np.clip(np.rint(p) + o, lo, hi)) for o in offsets])])
        for nxt in trials:
            nxt = np.clip(nxt, lo, hi)
            drop = value(p) - value(nxt)
            if drop > 0:
                break
        if drop <= 0:  # no more descent: at a seed (or stuck)
            break
        p = nxt
        path.append(p.copy())
        # Stop within `tol` cells of a seed: what is left is below the U lost over that many cells
        # at the current rate (in U's units, whatever the cost's scale).
        near = tol / step * drop
        if value(p) - floor <= near:
            break
    out = np.array(path)
    if len(out) > limit and value(out[-1]) - floor > 4 * near:
        raise SolverError("grid.geodesic_path: the descent did not reach a seed")
    return out


def _inverse_metric(metric: Any, shape: tuple) -> np.ndarray | None:
    if metric is None:
        return None
    # The marching's own checks (a path descends the field that metric produced): SPD, so invertible.
    return np.linalg.inv(check_metric(metric, tuple(shape), "grid.geodesic_path"))
