"""Metrics from images (Peyré & Cohen §2): potentials W for grid Fast Marching."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import ndimage

from ..errors import InputError

__all__ = ["intensity_potential", "edge_potential", "rescale"]


def _image(image: Any, where: str) -> np.ndarray:
    f = np.asarray(image, dtype=np.float64)
    if f.ndim not in (2, 3) or not np.all(np.isfinite(f)):
        raise InputError(f"{where}: image must be a finite 2D or 3D array")
    return f


def rescale(W: Any, eps: float = 1e-2) -> np.ndarray:
    """W linearly rescaled to [eps, 1] (eps > 0 keeps the metric positive)."""
    w = np.asarray(W, dtype=np.float64)
    span = w.max() - w.min()
    return eps + (1 - eps) * ((w - w.min()) / span if span > 0 else np.zeros_like(w))


def intensity_potential(image: Any, value: float, eps: float = 1e-2) -> np.ndarray:
    """W = 1/(ε + |f − c|)⁻¹ … that is, cheap where the image is close to ``value``: W = ε + |f − c|
    rescaled to [ε, 1] (paths follow structures of intensity c: vessels, roads)."""
    f = _image(image, "intensity_potential")
    return rescale(np.abs(f - value), eps)


def edge_potential(image: Any, sigma: float = 1.0, eps: float = 1e-2, *, stop_at_edges: bool = False) -> np.ndarray:
    """ε + G_σ ∗ ‖∇f‖ rescaled to [ε, 1] (paths avoid edges), or its inverse with
    ``stop_at_edges=True`` (cheap along edges: paths follow contours)."""
    f = _image(image, "edge_potential")
    g = np.sqrt(sum(ndimage.gaussian_filter(f, sigma, order=tuple(int(k == a) for k in range(f.ndim))) ** 2
                    for a in range(f.ndim)))
    w = rescale(g, eps)
    return rescale(1.0 / w, eps) if stop_at_edges else w
