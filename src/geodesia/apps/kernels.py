"""Geodesic kernels and their positive definiteness (Feragen, Lauze & Hauberg, CVPR 2015).

The Gaussian kernel exp(−λ d²) is positive definite for every λ only when the metric space is
flat; the Laplacian kernel exp(−λ d) is for every λ exactly when d is conditionally negative
definite. Curved surfaces break the first: check before using a geodesic kernel in an SVM/GP.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..errors import GeodesiaWarning, InputError

__all__ = ["geodesic_kernel", "smallest_eigenvalue"]


def smallest_eigenvalue(K: Any) -> float:
    """The smallest eigenvalue of a symmetric matrix (dense)."""
    return float(np.linalg.eigvalsh(np.asarray(K, dtype=np.float64))[0])


def geodesic_kernel(D: Any, kind: str = "laplacian", lam: float = 1.0, *, check: bool = True) -> np.ndarray:
    """K = exp(−λ D) (``"laplacian"``) or exp(−λ D²) (``"gaussian"``) from a distance matrix D.

    With ``check`` (default), the smallest eigenvalue is computed and a `GeodesiaWarning` raised
    when K is not positive semi-definite (beyond round-off).
    """
    d = np.asarray(D, dtype=np.float64)
    if d.ndim != 2 or d.shape[0] != d.shape[1]:
        raise InputError(f"geodesic_kernel: D must be a square matrix; got shape {d.shape}")
    if not np.all(np.isfinite(d)) or np.any(d < 0):
        raise InputError("geodesic_kernel: D must hold finite non-negative distances")
    if not (np.isfinite(lam) and lam > 0):
        raise InputError(f"geodesic_kernel: lam must be > 0; got {lam!r}")
    d = 0.5 * (d + d.T)
    if kind == "laplacian":
        K = np.exp(-lam * d)
    elif kind == "gaussian":
        K = np.exp(-lam * d * d)
    else:
        raise InputError(f"geodesic_kernel: kind must be 'laplacian' or 'gaussian'; got {kind!r}")
    if check:
        low = smallest_eigenvalue(K)
        if low < -1e-10 * len(K):
            warnings.warn(f"geodesic_kernel: the {kind} kernel is not positive definite here "
                          f"(smallest eigenvalue {low:.3g}); geodesic Gaussian kernels are PD only on flat spaces",
                          GeodesiaWarning, stacklevel=2)
    return K
