"""Metrics from images (Peyré & Cohen §2): potentials W and tensor metrics H for grid Fast Marching."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import ndimage

from ..errors import InputError

__all__ = ["intensity_potential", "edge_potential", "rescale", "structure_tensor", "tensor_metric", "anisotropy",
           "with_anisotropy"]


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


def _gradient(f: np.ndarray, sigma: float) -> list[np.ndarray]:
    """∇f by Gaussian derivatives of width ``sigma`` (centred differences when 0), per axis."""
    if sigma > 0:
        return [ndimage.gaussian_filter(f, sigma, order=tuple(int(k == a) for k in range(f.ndim))) for a in range(f.ndim)]
    return list(np.gradient(f))


def structure_tensor(image: Any, sigma: float = 2.0, *, gradient_sigma: float = 1.0) -> np.ndarray:
    """The structure tensor T = G_σ ∗ T₀ of equation (8) of Peyré & Cohen, as (*shape, d, d).

    T₀ = v vᵀ with v = (∇f)⊥, the direction of the level line (in 2D; in 3D the analogue
    |∇f|² Id − ∇f ∇fᵀ, the level surface's plane); ∇f by Gaussian derivatives of width
    ``gradient_sigma`` (to cancel noise), each entry of T₀ smoothed by G_σ. T's dominant
    eigenvector follows edges and texture orientation.
    """
    f = _image(image, "structure_tensor")
    if not (sigma >= 0 and gradient_sigma >= 0):
        raise InputError(f"structure_tensor: sigma and gradient_sigma must be >= 0; got {sigma}, {gradient_sigma}")
    g = np.stack(_gradient(f, gradient_sigma), -1)
    d = f.ndim
    T0 = np.einsum("...i,...i->...", g, g)[..., None, None] * np.eye(d) - g[..., :, None] * g[..., None, :]
    if sigma > 0:
        for a in range(d):
            for b in range(a, d):
                T0[..., a, b] = ndimage.gaussian_filter(T0[..., a, b], sigma)
                T0[..., b, a] = T0[..., a, b]
    return T0


def _tensor_field(T: Any, where: str) -> np.ndarray:
    t = np.asarray(T, dtype=np.float64)
    if t.ndim < 2 or t.shape[-1] != t.shape[-2] or t.shape[-1] not in (2, 3) or not np.all(np.isfinite(t)):
        raise InputError(f"{where}: expected a finite (..., d, d) tensor field with d = 2 or 3; got shape {t.shape}")
    if np.any(np.abs(t - np.swapaxes(t, -1, -2)) > 1e-10 * (np.abs(t).max() + 1e-300)):
        raise InputError(f"{where}: the tensors must be symmetric")
    return t


def tensor_metric(T: Any, psi: Any = None, eps: float = 1e-2) -> np.ndarray:
    """A Riemannian metric from a tensor field by mapping its eigenvalues (equation (9)):
    T = Σ μᵢ eᵢeᵢᵀ ⟹ H = Σ ψ(μᵢ) eᵢeᵢᵀ, with ψ(μ) = 1/(ε + |μ|) by default (decreasing: moving
    along T's dominant direction, an edge or a texture's orientation, is cheap). ``psi`` may be any
    vectorised function returning positive values. (The paper prints e₁e₂ᵀ in the first term; it
    is e₁e₁ᵀ.)"""
    t = _tensor_field(T, "tensor_metric")
    if not eps > 0:
        raise InputError(f"tensor_metric: eps must be > 0; got {eps!r}")
    mu, e = np.linalg.eigh(t)
    mapped = 1.0 / (eps + np.abs(mu)) if psi is None else np.asarray(psi(mu), dtype=np.float64)
    if mapped.shape != mu.shape or not np.all(np.isfinite(mapped)) or np.any(mapped <= 0):
        raise InputError("tensor_metric: psi must map the eigenvalues to positive finite values")
    return np.einsum("...ik,...k,...jk->...ij", e, mapped, e)


def anisotropy(H: Any) -> np.ndarray:
    """α(x) = (λ_max − λ_min)/(λ_max + λ_min) ∈ [0, 1] of each tensor (equation (2); 0: isotropic).
    (The closed form printed next to it, 2√(ab − c²)/(a + b), is 2√(λ₁λ₂)/(λ₁ + λ₂) — a typo.)"""
    lam = np.linalg.eigvalsh(_tensor_field(H, "anisotropy"))
    lo, hi = lam[..., 0], lam[..., -1]
    if np.any(lo <= 0):
        raise InputError("anisotropy: the tensors must be positive definite")
    return (hi - lo) / (hi + lo)


def with_anisotropy(H: Any, alpha: float, *, normalize: bool = True) -> np.ndarray:
    """The same eigenvectors with eigenvalues reset to anisotropy ``alpha`` (Figs. 2 and 11):
    λ_max = m(1 + α), λ_min = m(1 − α) (a 3D middle eigenvalue keeps its relative place), m = 1
    with ``normalize`` or the mean of the extreme eigenvalues. α → 0 makes the metric Euclidean;
    the ordering of directions is kept (the cheap direction stays cheap)."""
    h = _tensor_field(H, "with_anisotropy")
    if not 0 <= alpha < 1:
        raise InputError(f"with_anisotropy: alpha must be in [0, 1); got {alpha!r}")
    lam, e = np.linalg.eigh(h)
    lo, hi = lam[..., :1], lam[..., -1:]
    if np.any(lo <= 0):
        raise InputError("with_anisotropy: the tensors must be positive definite")
    m = np.ones_like(lo) if normalize else (lo + hi) / 2
    rel = np.where(hi > lo, (lam - lo) / np.where(hi > lo, hi - lo, 1.0), 0.5)  # 0 … 1 along the spectrum
    new = m * (1 - alpha + 2 * alpha * rel)
    return np.einsum("...ik,...k,...jk->...ij", e, new, e)
