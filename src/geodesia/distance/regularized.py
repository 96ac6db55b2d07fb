"""Regularized geodesic distances by convex optimisation (Edelstein, Guillen, Solomon & Ben-Chen,
"A Convex Optimization Framework for Regularized Geodesic Distances", SIGGRAPH 2023).

The geodesic distance is the largest u with |∇u| ≤ 1 that vanishes on the sources. Adding a
Dirichlet regulariser gives

    minimise  −∫u + (α/2)∫|∇u|²   subject to  |∇u| ≤ 1 per face,  u = 0 on the sources,

a strictly convex problem whose minimiser is smooth for α > 0 and tends to the exact distance
as α → 0. Solved by ADMM (Algorithm 1 of the paper) with z = ∇u per face: the u-step is a
back-substitution with one factorisation reused for every ρ and every query (the pinned sources
enter through a small Schur complement), the z-step a projection onto the unit disc per face,
the y-step a dual update; ρ adapts by residual balancing, with over-relaxation.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from .. import operators
from ..errors import GeodesiaWarning, InputError
from ..linalg import factorize
from ..mesh import TriangleMesh
from ..points import as_points

__all__ = ["RegularizedSolver"]


class RegularizedSolver:
    """Dirichlet-regularised geodesic distances (ADMM).

    Parameters
    ----------
    mesh : TriangleMesh
    alpha : float
        Regularisation weight (≥ 0), in units of length: 0 gives the plain max-|∇u| ≤ 1 distance,
        larger values smoother fields (the paper uses α ≈ 0.01–0.1 × the mesh size).
    laplacian : {"intrinsic_delaunay", "cotan"}
        Triangulation for the operators (as in `HeatSolver`).
    max_iterations, abs_tol, rel_tol : ADMM stopping (the reference tolerances 5e-6 and 1e-2).
    warm_start : start from the heat method's distance (fewer iterations).

    Notes
    -----
    Cost: one sparse factorisation in the constructor; per query, one solve per pinned source
    (Schur complement) and per iteration one back-substitution plus O(m) vector work.
    ``solver.last_iterations`` reports the iterations of the last query; hitting the cap raises
    a `GeodesiaWarning`. Face-point sources pin their face's corners to the in-face distances.
    Only the Dirichlet regulariser is implemented (the vector-field and Hessian ones are not yet).
    """

    def __init__(self, mesh: TriangleMesh, *, alpha: float = 0.0, laplacian: str = "intrinsic_delaunay",
                 max_iterations: int = 2000, abs_tol: float = 5e-6, rel_tol: float = 1e-2, warm_start: bool = True,
                 backend: str = "auto"):
        where = "RegularizedSolver"
        if not isinstance(mesh, TriangleMesh):
            raise InputError(f"{where}: mesh must be a TriangleMesh; got {type(mesh).__name__}")
        if not (np.isfinite(alpha) and alpha >= 0):
            raise InputError(f"{where}: alpha must be >= 0; got {alpha!r}")
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, (int, np.integer)) or max_iterations < 1:
            raise InputError(f"{where}: max_iterations must be an integer >= 1; got {max_iterations!r}")
        if laplacian == "cotan":
            mesh.require_nondegenerate("RegularizedSolver(laplacian='cotan')")
        self.mesh, self.alpha = mesh, float(alpha)
        self.max_iterations, self.abs_tol, self.rel_tol = int(max_iterations), float(abs_tol), float(rel_tol)
        self.warm_start = bool(warm_start)
        tri = operators._triangulation(mesh, laplacian)
        self._active = np.flatnonzero(np.asarray(mesh.vertex_components) >= 0)
        index = np.full(mesh.n_vertices, -1, dtype=np.int64)
        index[self._active] = np.arange(len(self._active))
        self._index = index
        faces = index[tri.faces]
        n = len(self._active)
        self._G = operators.gradient(faces, tri.lengths, n)                  # (2F, n) per-face frames
        self._area = np.repeat(tri.weight * operators.face_areas(tri.lengths), 2)  # per gradient row
        self._D = operators.divergence(faces, tri.lengths, n, tri.weight)    # Gᵀ A
        L = operators.cotan_laplacian(faces, tri.lengths, n, tri.weight)
        M = operators.mass_matrix(faces, tri.lengths, n, weight=tri.weight)
        self._vertex_area = M.diagonal()
        scale = L.diagonal().mean() / max(M.diagonal().mean(), 1e-300)
        self._factor = factorize((L + 1e-10 * scale * M).tocsc(), backend)
        self.backend = self._factor.backend
        self._components = np.asarray(mesh.vertex_components)[self._active]
        self._total_area = float(self._vertex_area.sum())
        self.last_iterations = 0

    def distance(self, sources: Any) -> np.ndarray:
        """(n_vertices,) regularised distance from ``sources``; inf on components without one."""
        where = "RegularizedSolver.distance"
        pts = as_points(self.mesh, sources, where)
        pinned, values = self._pins(pts)
        out = np.full(self.mesh.n_vertices, np.inf)
        if len(pinned) == 0:
            out[pts.vertex[pts.is_vertex]] = 0.0
            return out
        lit = np.zeros(self.mesh.n_components, dtype=bool)
        lit[self._components[pinned]] = True
        u = self._admm(pinned, values, sources)
        keep = lit[self._components]
        out[self._active[keep]] = np.maximum(u[keep], 0.0)
        out[pts.vertex[pts.is_vertex]] = 0.0
        return out

    # ------------------------------------------------------------------ steps
    def _pins(self, pts):
        """Active indices pinned by the sources and their values (0, or in-face corner distances)."""
        pinned, values = [], []
        for v, f, b in zip(pts.vertex, pts.face, pts.bary):
            if v >= 0:
                if self._index[v] >= 0:
                    pinned.append(self._index[v])
                    values.append(0.0)
            else:
                corners = self.mesh.faces[f]
                p = b @ self.mesh.vertices[corners]
                for c in corners:
                    pinned.append(self._index[c])
                    values.append(float(np.linalg.norm(self.mesh.vertices[c] - p)))
        if not pinned:
            return np.zeros(0, np.int64), np.zeros(0)
        pinned, values = np.array(pinned), np.array(values)
        order = np.argsort(values, kind="stable")
        first = np.unique(pinned[order], return_index=True)[1]
        return pinned[order][first], values[order][first]

    def _admm(self, pinned: np.ndarray, values: np.ndarray, sources: Any) -> np.ndarray:
        G, D, area = self._G, self._D, self._area
        n = G.shape[1]
        # Constrained solves K u = r with u[pinned] = values: u = K⁻¹(r − E λ), λ from a k×k system.
        E = np.zeros((n, len(pinned)))
        E[pinned, np.arange(len(pinned))] = 1.0
        Kinv_E = self._factor.solve(E)
        S = Kinv_E[pinned]  # (k, k)

        def solve(rhs: np.ndarray) -> np.ndarray:
            x = self._factor.solve(rhs)
            lam = np.linalg.solve(S, x[pinned] - values)
            return x - Kinv_E @ lam

        rho = np.sqrt(self._total_area)  # the paper's scaling of the penalty
        relax, mu, tau = 1.7, 10.0, 2.0
        if self.warm_start:
            from .heat import HeatSolver

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", GeodesiaWarning)
                u0 = HeatSolver(self.mesh).distance(sources)[self._active]
            u0 = np.where(np.isfinite(u0), u0, 0.0)
        else:
            u0 = np.zeros(n)
        z = _project(G @ u0)
        y = np.zeros_like(z)
        b = self._vertex_area  # ∫u as A_Vᵀu
        sqrt_rows, sqrt_n = np.sqrt(len(z)), np.sqrt(n)
        u = u0
        for it in range(1, self.max_iterations + 1):
            rhs = b - D @ y + rho * (D @ z)
            u = solve(rhs / (self.alpha + rho))
            gu = G @ u
            z_old = z
            gu_hat = relax * gu + (1 - relax) * z_old
            z = _project(gu_hat + y / rho)
            y = y + rho * (gu_hat - z)
            # Residuals in the area-weighted norms of the problem.
            r = np.sqrt(np.sum(area * (gu - z) ** 2))
            s = rho * np.sqrt(np.sum((D @ (z - z_old)) ** 2 / np.maximum(self._vertex_area, 1e-300)))
            eps_pri = self.abs_tol * sqrt_rows * np.sqrt(self._total_area / len(z)) + self.rel_tol * max(
                np.sqrt(np.sum(area * gu ** 2)), np.sqrt(np.sum(area * z ** 2)))
            eps_dual = self.abs_tol * sqrt_n + self.rel_tol * np.sqrt(
                np.sum((D @ y) ** 2 / np.maximum(self._vertex_area, 1e-300)))
            if r <= eps_pri and s <= eps_dual:
                break
            if r > mu * s:
                rho *= tau
            elif s > mu * r:
                rho /= tau
        else:
            warnings.warn(f"RegularizedSolver: ADMM stopped at max_iterations={self.max_iterations} before "
                          "reaching the tolerances", GeodesiaWarning, stacklevel=3)
        self.last_iterations = it
        return u


def _project(v: np.ndarray) -> np.ndarray:
    """Per face (pairs of rows), the projection onto the unit disc."""
    g = v.reshape(-1, 2)
    norm = np.hypot(g[:, 0], g[:, 1])
    scale = np.where(norm > 1, 1 / np.maximum(norm, 1e-300), 1.0)
    return (g * scale[:, None]).reshape(-1)
