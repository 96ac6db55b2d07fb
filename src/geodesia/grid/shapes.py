"""Geodesic descriptors of 2D (and 3D) binary shapes (Peyré & Cohen §3.1; Ion et al. 2008).

Distances inside a shape S (a boolean mask) by grid Fast Marching with the outside as obstacle;
the eccentricity E_S(x) = max_{y ∈ ∂S} d_S(x, y) (eccentric points lie on the boundary, Theorem 3)
and the α-eccentricity (∫_S d_S(x, y)^α dy)^(1/α) from farthest-point samples, with the histogram
descriptor of `geodesia.eccentricity_histogram` for retrieval.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import ndimage

from ..errors import InputError
from .marching import distance

__all__ = ["ShapeEccentricity", "shape_eccentricity", "shape_distance"]


def _inside(mask: Any, where: str) -> np.ndarray:
    m = np.asarray(mask).astype(bool)
    if m.ndim not in (2, 3) or not m.any():
        raise InputError(f"{where}: the shape must be a non-empty 2D or 3D boolean array")
    return m


def shape_distance(shape_mask: Any, seed: Any, spacing: Any = 1.0, **options: Any) -> np.ndarray:
    """Geodesic distance inside the shape (True pixels) from ``seed`` (index coordinates)."""
    inside = _inside(shape_mask, "shape_distance")
    return distance([seed], inside.shape, spacing, mask=~inside, **options)


@dataclass(frozen=True, eq=False)
class ShapeEccentricity:
    """``values``: eccentricity per pixel (inf outside the shape); ``samples``: the boundary
    samples used (index coordinates); ``radius``: their covering radius along the boundary, so
    ``values`` ≥ E − radius for the max form."""

    values: np.ndarray
    samples: np.ndarray
    radius: float


def _farthest_samples(inside: np.ndarray, candidates: np.ndarray, k: int, spacing) -> tuple[list, list, float]:
    """Farthest point sampling of ``candidates`` (pixel indices) with geodesic fields inside."""
    first = tuple(candidates[0])
    fields = [distance([first], inside.shape, spacing, mask=~inside)]
    chosen = [first]
    nearest = fields[0].copy()
    radius = np.inf
    for _ in range(k - 1):
        values = nearest[tuple(candidates.T)]
        values = np.where(np.isfinite(values), values, -1.0)
        j = int(np.argmax(values))
        radius = float(values[j])
        if radius <= 0:
            break
        chosen.append(tuple(candidates[j]))
        fields.append(distance([chosen[-1]], inside.shape, spacing, mask=~inside))
        nearest = np.minimum(nearest, fields[-1])
    values = nearest[tuple(candidates.T)]
    return chosen, fields, float(np.max(np.where(np.isfinite(values), values, 0.0)))


def shape_eccentricity(shape_mask: Any, *, n_samples: int = 48, alpha: float | None = None,
                       spacing: Any = 1.0) -> ShapeEccentricity:
    """Eccentricity of every pixel of a binary shape (max form), or its α-eccentricity.

    Max form: the boundary is sampled by farthest points (geodesic inside the shape) and
    E(x) ≈ max_s d(x, s), within the samples' covering radius below E. α form: interior samples
    weighted by the area of their geodesic Voronoi cells. Cost: ``n_samples`` grid solves.
    """
    inside = _inside(shape_mask, "shape_eccentricity")
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 1:
        raise InputError(f"shape_eccentricity: n_samples must be an integer >= 1; got {n_samples!r}")
    if alpha is not None and not (np.isfinite(alpha) and alpha > 0):
        raise InputError(f"shape_eccentricity: alpha must be > 0; got {alpha!r}")
    if alpha is None:
        boundary = inside & ~ndimage.binary_erosion(inside)
        candidates = np.argwhere(boundary)
    else:
        candidates = np.argwhere(inside)
    chosen, fields, radius = _farthest_samples(inside, candidates, int(n_samples), spacing)
    F = np.stack(fields)
    if alpha is None:
        values = np.max(np.where(np.isfinite(F), F, -np.inf), axis=0)
    else:
        cells = np.argmin(np.where(np.isfinite(F), F, np.inf), axis=0)
        weights = np.bincount(cells[inside], minlength=len(chosen)).astype(float)
        values = (np.tensordot(weights, np.where(np.isfinite(F), F, 0.0) ** alpha, axes=1)) ** (1 / alpha)
    values = np.where(inside, values, np.inf)
    return ShapeEccentricity(values, np.array(chosen, dtype=float), radius)
