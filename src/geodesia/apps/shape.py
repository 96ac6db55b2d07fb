"""Eccentricity descriptors and shape retrieval (Peyré & Cohen §3.1, Hamza & Krim; Ion et al.).

E(x) = max_y d(x, y) and the α-eccentricity E_α(x) = (∫ d(x, y)^α dy)^(1/α), computed from the
distance fields of a farthest-point sample instead of the all-pairs matrix: the farthest point of
any x lies within the sample's covering radius ε of a sample, so the estimate is within ε below E.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from .. import operators
from ..errors import InputError
from ..mesh import TriangleMesh
from ._solvers import make_solver
from .sampling import farthest_point_sampling

__all__ = ["Eccentricity", "eccentricity", "eccentricity_histogram", "histogram_distance", "retrieve"]


@dataclass(frozen=True, eq=False)
class Eccentricity:
    """Per-vertex eccentricity with its guaranteed bracket.

    Attributes
    ----------
    values : (n,) estimate of E(x) (or of E_α(x) when ``alpha`` was given).
    upper : (n,) an upper bound of E(x) (min_s d(x, s) + E(s)); E lies in [values, upper] for
        the max form (``alpha=None``).
    samples : the sample vertices whose fields were used; ``radius``: their covering radius.
    """

    values: np.ndarray
    upper: np.ndarray
    samples: np.ndarray
    radius: float


def eccentricity(mesh: TriangleMesh, *, n_samples: int = 64, alpha: float | None = None,
                 method: str = "fast_marching", seed: int = 0) -> Eccentricity:
    """Geodesic eccentricity of every vertex (max form, or the α-integral form).

    ``n_samples`` farthest-point samples (their distance fields are the cost: n_samples solves).
    Max form: E(x) ≥ max_s d(x, s) ≥ E(x) − ε. α form: the integral is a quadrature over the
    samples weighted by the area of their Voronoi cells.
    """
    where = "eccentricity"
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 1:
        raise InputError(f"{where}: n_samples must be an integer >= 1; got {n_samples!r}")
    if alpha is not None and not (np.isfinite(alpha) and alpha > 0):
        raise InputError(f"{where}: alpha must be > 0; got {alpha!r}")
    fps = farthest_point_sampling(mesh, int(n_samples), method=method, seed=seed)
    solver = make_solver(mesh, method, where)
    fields = np.stack([solver.distance(int(s)) for s in fps.samples])  # (k, n)
    finite = np.where(np.isfinite(fields), fields, -np.inf)
    lower = finite.max(axis=0)
    ecc_of_samples = np.array([f[np.isfinite(f)].max() for f in fields])
    upper = np.min(np.where(np.isfinite(fields), fields + ecc_of_samples[:, None], np.inf), axis=0)
    if alpha is None:
        values = lower
    else:
        area = operators.lumped_mass(mesh.faces, mesh.face_areas, mesh.n_vertices)
        cell_area = np.bincount(np.maximum(fps.labels, 0), weights=np.where(fps.labels >= 0, area, 0),
                                minlength=len(fps.samples))
        powered = np.where(np.isfinite(fields), fields, 0.0) ** alpha
        values = (cell_area @ powered) ** (1 / alpha)
    values = np.where(np.isfinite(lower), values, np.inf)
    out = Eccentricity(values, upper, fps.samples, float(fps.radii[-1]))
    for a in (out.values, out.upper):
        a.flags.writeable = False
    return out


def eccentricity_histogram(values: Any, bins: int = 32, weights: Any = None) -> np.ndarray:
    """The normalised histogram descriptor h(i) of (E − min E)/(max E − min E) (Definition 12).

    ``weights`` (e.g. vertex areas) makes it a histogram of surface area, less sensitive to
    sampling density; the result sums to 1.
    """
    e = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(e)
    if not ok.any():
        raise InputError("eccentricity_histogram: no finite values")
    e = e[ok]
    span = e.max() - e.min()
    scaled = (e - e.min()) / span if span > 0 else np.zeros_like(e)
    w = None if weights is None else np.asarray(weights, dtype=np.float64)[ok]
    h, _ = np.histogram(np.clip(scaled, 0, 1), bins=int(bins), range=(0, 1), weights=w)
    return h / h.sum()


def histogram_distance(h1: Any, h2: Any) -> float:
    """δ(h, h̃) = (Σ (h(i) − h̃(i))²)^½ between two descriptors of equal length."""
    a, b = np.asarray(h1, dtype=float), np.asarray(h2, dtype=float)
    if a.shape != b.shape:
        raise InputError(f"histogram_distance: descriptors differ in shape {a.shape} vs {b.shape}")
    return float(np.sqrt(np.sum((a - b) ** 2)))


def retrieve(query: Any, database: Sequence[Any], k: int = 1) -> np.ndarray:
    """Indices of the ``k`` descriptors of ``database`` nearest to ``query`` (nearest first)."""
    d = np.array([histogram_distance(query, h) for h in database])
    return np.argsort(d, kind="stable")[: int(k)]
