"""Regularized geodesic distances by convex optimisation (Edelstein, Guillen, Solomon & Ben-Chen,
"A Convex Optimization Framework for Regularized Geodesic Distances", SIGGRAPH 2023).

The geodesic distance is the largest u with |∇u| ≤ 1 that vanishes on the sources. Adding a
Dirichlet regulariser gives

    minimise  −∫u + (α/2)∫|∇u|²   subject to  |∇u| ≤ 1 per face,  u = 0 on the sources,

a strictly convex problem whose minimiser is smooth for α > 0 and tends to the exact distance
as α → 0. Solved by ADMM (Algorithm 1 of the paper) with z = ∇u per face: the u-step is a
back-substitution with one factorisation reused for every ρ and every query (the pinned sources
enter through a small Schur complement), the z-step a projection onto the unit disc per face,
the y-step a dual update (z, y and the residuals in one fused C++ pass); ρ adapts by residual
balancing relative to the tolerances, with over-relaxation.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import scipy.sparse as sp

from .. import _core, operators
from ..errors import GeodesiaWarning, InputError, SolverError
from ..linalg import factorize
from ..mesh import TriangleMesh
from ..points import as_points

__all__ = ["RegularizedSolver"]


class RegularizedSolver:
    """Regularised geodesic distances (ADMM; Dirichlet, vector-field alignment or Hessian energy).

    Parameters
    ----------
    mesh : TriangleMesh
    alpha : float
        Regularisation weight (≥ 0), in units of length: 0 gives the plain max-|∇u| ≤ 1 distance,
        larger values smoother fields (the paper uses α ≈ 0.01–0.1 × the mesh size).
    laplacian : {"intrinsic_delaunay", "cotan"} or None
        Triangulation for the operators (as in `HeatSolver`); None: intrinsic Delaunay, except
        cotan for the vector-field regulariser (its field is per mesh face).
    max_iterations, abs_tol, rel_tol : ADMM stopping (the reference tolerances 5e-6 and 1e-2).
    warm_start : start from the heat method's distance (fewer iterations).
    source_disc : float
        Radius, in mean edge lengths, of a geodesic disc around the sources on whose faces the
        gradient bound is relaxed to what the exact distance needs there, |∇(I d)| (I: the
        piecewise-linear interpolant; d from the exact solver, stopped at the radius). 0 (the
        default) solves the paper's discretisation, whose α → 0 limit sits below the exact
        distance by O(h): near a point source the exact distance is a cone, its interpolant
        has |∇| = 1 + O(h²/r²) on a face at distance r, and the bound |∇u| ≤ 1 makes up the
        difference there. 3–5 removes most of that (see the README).

    Notes
    -----
    Cost: one sparse factorisation in the constructor; per query, one solve per pinned source
    (Schur complement) and per iteration one back-substitution plus O(m) vector work.
    ``solver.last_iterations`` reports the iterations of the last query; hitting the cap raises
    a `GeodesiaWarning`. Face-point sources pin their face's corners to the in-face distances.
    Regularisers (``regularizer``): ``"dirichlet"`` E = ½∫|∇u|² (W = the cotan Laplacian);
    ``"vector_field"`` E = ½∫|∇u|² + β(∇u·v⊥)² for a unit direction field v per face (``field``,
    (n_faces, 3), projected onto each face): gradients across the field cost 1 + β, so the
    distance grows preferably along v; ``"hessian"`` E = ½∫(Δu)² (W = L M⁻¹ L, the squared
    cotan Laplacian): on flat interiors the Hessian energy ∫|∇²u|² (they differ by boundary terms
    and, on curved surfaces, by ∫K|∇u|²), with natural boundary conditions (Δu = 0 imposed
    weakly at the boundary). For the last two the u-step matrix αW + ρL is refactored when ρ
    adapts (cached per ρ).
    """

    def __init__(self, mesh: TriangleMesh, *, alpha: float = 0.0, regularizer: str = "dirichlet",
                 field: Any = None, beta: float = 10.0, laplacian: str | None = None,
                 max_iterations: int = 2000, abs_tol: float = 5e-6, rel_tol: float = 1e-2, warm_start: bool = True,
                 backend: str = "auto", source_disc: float = 0.0):
        where = "RegularizedSolver"
        if regularizer not in ("dirichlet", "vector_field", "hessian"):
            raise InputError(f"{where}: regularizer must be 'dirichlet', 'vector_field' or 'hessian'; got {regularizer!r}")
        if laplacian is None:  # a per-face field lives on the mesh's own faces
            laplacian = "cotan" if regularizer == "vector_field" else "intrinsic_delaunay"
        if regularizer == "vector_field" and laplacian != "cotan":
            raise InputError(f"{where}: the vector_field regularizer needs laplacian='cotan' (the field is per mesh face)")
        if not isinstance(mesh, TriangleMesh):
            raise InputError(f"{where}: mesh must be a TriangleMesh; got {type(mesh).__name__}")
        if not (np.isfinite(alpha) and alpha >= 0):
            raise InputError(f"{where}: alpha must be >= 0; got {alpha!r}")
        if not (isinstance(source_disc, (int, float, np.integer, np.floating)) and np.isfinite(source_disc)
                and source_disc >= 0):
            raise InputError(f"{where}: source_disc must be a finite number >= 0; got {source_disc!r}")
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, (int, np.integer)) or max_iterations < 1:
            raise InputError(f"{where}: max_iterations must be an integer >= 1; got {max_iterations!r}")
        if laplacian == "cotan":
            mesh.require_nondegenerate("RegularizedSolver(laplacian='cotan')")
        self.mesh, self.alpha = mesh, float(alpha)
        self.max_iterations, self.abs_tol, self.rel_tol = int(max_iterations), float(abs_tol), float(rel_tol)
        self.warm_start = bool(warm_start)
        tri = operators._triangulation(mesh, laplacian)
        self._active, self._index, faces = operators.referenced_numbering(mesh, tri.faces)
        n = len(self._active)
        self._G = operators.gradient(faces, tri.lengths, n)                  # (2F, n) per-face frames
        face_weight = tri.weight * operators.face_areas(tri.lengths)
        self._area = np.repeat(face_weight, 2)  # per gradient row
        self._D = operators.divergence(faces, tri.lengths, n, tri.weight)    # Gᵀ A
        L = operators.cotan_laplacian(faces, tri.lengths, n, tri.weight)
        self._vertex_area = operators.lumped_mass(faces, face_weight, n)
        M = sp.diags(self._vertex_area).tocsr()
        # The ADMM z/y step runs fused in C++ (the same per-face frames as G), on the faces sorted
        # by their lowest vertex: the pass gathers and scatters by vertex, and memory is its cost
        # (20 % faster on armadillo, and it evicts less of the factor the next solve reads).
        self._step_order = np.argsort(faces.min(axis=1), kind="stable")
        o = self._step_order
        step_args = (np.ascontiguousarray(faces[o], dtype=np.int64), np.ascontiguousarray(operators.hat_gradients(tri.lengths)[o]),
                     np.ascontiguousarray(face_weight[o]), np.maximum(self._vertex_area, 1e-300))
        self._step = _core.AdmmGradientStep(*step_args)
        self.source_disc = float(source_disc)
        self._disc_step_args = step_args if self.source_disc > 0 else None  # rescaled per query
        self._exact = None  # the source disc's exact distances (refuses non-manifold meshes: say so now)
        if self.source_disc > 0:
            from .exact import ExactSolver

            try:
                self._exact = ExactSolver(mesh)
            except InputError as exc:
                raise type(exc)(f"{where}(source_disc={self.source_disc:g}) takes the disc from the exact solver: {exc}") from None
        shift = operators._definite_shift(L, self._vertex_area)
        self._eps_M = shift * M
        self._factor = factorize(operators.scaled_plus_diagonal(L, 1.0, shift * self._vertex_area), backend)
        self.backend = self._factor.backend
        self.regularizer, self._backend_name = regularizer, backend
        self._L = L
        self._W = None  # Dirichlet: W = L, so (αW + ρL) = (α + ρ)L and one factorisation serves every ρ
        if regularizer == "vector_field":
            self._W = self._alignment_energy(mesh, tri, field, beta, where)
        elif regularizer == "hessian":
            self._W = (L @ sp.diags(1.0 / np.maximum(self._vertex_area, 1e-300)) @ L).tocsr()
        self._factors: dict = {}  # ρ -> factorisation of αW + ρL (non-Dirichlet regularisers)
        self._components = np.asarray(mesh.vertex_components)[self._active]
        self._total_area = float(self._vertex_area.sum())
        self._heat = None  # the warm start's HeatSolver, built on first use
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
        u = self._admm(pinned, values, sources, *self._disc_relaxation(sources))
        keep = lit[self._components]
        out[self._active[keep]] = np.maximum(u[keep], 0.0)
        out[pts.vertex[pts.is_vertex]] = 0.0
        return out

    # ------------------------------------------------------------------ steps
    def _alignment_energy(self, mesh, tri, field, beta, where):
        """Gᵀ A T G with T_f = I + β v⊥v⊥ᵀ per face: gradients across the unit field v cost 1 + β."""
        V = np.asarray(field, dtype=np.float64) if field is not None else None
        if V is None or V.shape != (mesh.n_faces, 3) or not np.all(np.isfinite(V)):
            raise InputError(f"{where}: the vector_field regularizer needs field=(n_faces, 3) finite vectors")
        if not (np.isfinite(beta) and beta >= 0):
            raise InputError(f"{where}: beta must be >= 0; got {beta!r}")
        P = mesh.vertices[mesh.faces]
        e1 = P[:, 1] - P[:, 0]
        e1 /= np.maximum(np.linalg.norm(e1, axis=1, keepdims=True), 1e-300)
        n = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        e2 = np.cross(n, e1)
        v = np.stack([np.einsum("ij,ij->i", V, e1), np.einsum("ij,ij->i", V, e2)], 1)  # in each face's frame
        norm = np.linalg.norm(v, axis=1)
        if np.any(norm <= 1e-12 * max(norm.max(), 1e-300)):
            raise InputError(f"{where}: field vector of face {int(np.argmin(norm))} is zero or normal to the face")
        perp = np.stack([-v[:, 1], v[:, 0]], 1) / norm[:, None]
        m = len(perp)
        blocks = np.eye(2)[None] + beta * perp[:, :, None] * perp[:, None, :]  # (m, 2, 2)
        rows = np.repeat(2 * np.arange(m)[:, None] + np.arange(2)[None], 2, axis=1).reshape(m, 2, 2)
        cols = np.swapaxes(rows, 1, 2)
        T = sp.csr_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())), shape=(2 * m, 2 * m))
        G = self._G
        return (G.T @ sp.diags(self._area) @ T @ G).tocsr()

    def _factor_for(self, rho: float):
        """The factorisation of αW + ρL (cached per ρ; ρ only doubles or halves)."""
        return _cached_factor(self._factors, rho, lambda: self.alpha * self._W + rho * self._L + self._eps_M,
                              self._backend_name)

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

    def _disc_relaxation(self, sources: Any):
        """(the ADMM step, per-face bound in the step's face order or None) for ``sources``.

        |∇u| ≤ s_f is |∇u / s_f| ≤ 1: the step runs unchanged on the faces' hat gradients divided
        by s_f and their weights times s_f², which leaves Gᵀ A G — the factorised matrix — as it
        is (the augmented Lagrangian weighs those faces' residuals by s_f²)."""
        if self._disc_step_args is None:
            return self._step, None
        radius = self.source_disc * self.mesh.mean_edge_length
        d = self._exact.distance(sources, max_distance=radius)[self._active]
        faces, grad, weight, vertex_area = self._disc_step_args
        corner = d[faces]  # (F, 3) in the step's order; inf outside the disc
        inside = np.flatnonzero(np.isfinite(corner).all(axis=1))
        g = np.einsum("fi,fik->fk", corner[inside], grad[inside])  # ∇(I d) in each face's frame
        bound = np.linalg.norm(g, axis=1)
        steep = bound > 1.0
        if not steep.any():
            return self._step, None
        at, bound = inside[steep], bound[steep]
        grad, weight = grad.copy(), weight.copy()
        grad[at] /= bound[:, None, None]
        weight[at] *= bound * bound
        face_bound = np.ones(len(faces))
        face_bound[at] = bound
        return _core.AdmmGradientStep(faces, grad, weight, vertex_area), face_bound

    def _heat_start(self, sources: Any) -> np.ndarray:
        """The heat method's distance on the active vertices (0 where unreachable), its solver
        factored once per RegularizedSolver."""
        if self._heat is None:
            from .heat import HeatSolver

            self._heat = HeatSolver(self.mesh)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GeodesiaWarning)
            u0 = self._heat.distance(sources)[self._active]
        return np.where(np.isfinite(u0), u0, 0.0)

    def _admm(self, pinned: np.ndarray, values: np.ndarray, sources: Any, step=None, bound=None) -> np.ndarray:
        """ADMM with the fused ``step`` (default: the solver's own); ``bound``: per face in the
        step's order, the gradient bound s_f ≥ 1 that ``step`` was rescaled for (None: all 1)."""
        G, D = self._G, self._D
        step = self._step if step is None else step
        n = G.shape[1]
        # Constrained solves K u = r with u[pinned] = values: u = K⁻¹(r − E λ), λ from a k×k system
        # (its pieces cached per factorisation).
        E = np.zeros((n, len(pinned)))
        E[pinned, np.arange(len(pinned))] = 1.0
        schur: dict = {}

        def solve_with(factor, rhs: np.ndarray) -> np.ndarray:
            if id(factor) not in schur:
                Kinv_E = factor.solve(E)
                schur[id(factor)] = (Kinv_E, Kinv_E[pinned])
            Kinv_E, S = schur[id(factor)]
            x = factor.solve(rhs, check_finite=False)  # the step's norms catch a non-finite u
            if len(pinned) == 1:  # one pinned vertex (a vertex source): no LAPACK call per iteration
                x -= Kinv_E[:, 0] * ((x[pinned[0]] - values[0]) / S[0, 0])
                return x
            return x - Kinv_E @ np.linalg.solve(S, x[pinned] - values)

        # The u-step solves K u = scale·(b − D y + ρ D z): Dirichlet K = L with scale = 1/(α + ρ)
        # (one factorisation for every ρ), else K = αW + ρL (a factorisation per ρ).
        def scale(rho: float) -> float:
            return 1.0 / (self.alpha + rho) if self._W is None else 1.0

        def solve(scaled_rhs: np.ndarray, rho: float) -> np.ndarray:
            return solve_with(self._factor if self._W is None else self._factor_for(rho), scaled_rhs)

        rho = np.sqrt(self._total_area)  # the paper's scaling of the penalty
        relax, mu, tau = 1.7, 10.0, 2.0
        u = self._heat_start(sources) if self.warm_start else np.zeros(n)
        z = (G @ u).reshape(-1, 2)[self._step_order]  # in the step's face order from here on
        if bound is not None:  # the rescaled faces' z is ∇u / s_f; D z weighs it by s_f back
            z /= bound[:, None]
        z = np.ascontiguousarray(_project(z))
        unscaled = z if bound is None else (z.reshape(-1, 2) * bound[:, None]).reshape(-1)
        in_g_order = np.empty_like(unscaled)  # D's columns follow G's faces, not the step's
        in_g_order.reshape(-1, 2)[self._step_order] = unscaled.reshape(-1, 2)
        Dz, Dy = D @ in_g_order, np.zeros(n)  # D z and D y, updated in place by each step
        y = np.zeros_like(z)
        b = self._vertex_area  # ∫u as A_Vᵀu
        abs_pri = self.abs_tol * np.sqrt(self._total_area)
        abs_dual = self.abs_tol * np.sqrt(n)
        def rhs_at(rho: float) -> np.ndarray:  # the u-step's right-hand side (the pass writes it at a kept ρ)
            return scale(rho) * (b - Dy + rho * Dz)

        rhs = rhs_at(rho)
        for it in range(1, self.max_iterations + 1):
            u = np.ascontiguousarray(solve(rhs, rho))
            # z ← P(ĝ + y/ρ), y ← y + ρ(ĝ − z) with ĝ = relax·∇u + (1 − relax)·z, fused in C++;
            # the residuals come back as squared norms in the problem's area weights, and the
            # next right-hand side at this ρ is written into rhs (the numpy expression per
            # iteration was 4 % of one on spot).
            primal2, gradient2, z2, change2, dy2 = step(u, rho, relax, z, y, Dz, Dy, b, scale(rho), rhs)
            if not np.isfinite(gradient2):  # a non-finite u reaches every norm: stop at once
                raise SolverError(f"RegularizedSolver: the {self.backend} solves produced non-finite values")
            r, s = np.sqrt(primal2), rho * np.sqrt(change2)
            eps_pri = abs_pri + self.rel_tol * np.sqrt(max(gradient2, z2))
            eps_dual = abs_dual + self.rel_tol * np.sqrt(dy2)
            if r <= eps_pri and s <= eps_dual:
                break
            # Balance the residuals relative to their tolerances (Wohlberg 2017), not in absolute
            # terms: the two live in different units, and balancing them raw left ρ stuck with
            # the primal residual 100× over its tolerance (armadillo: 407 iterations, now 44).
            new_rho = _balanced(rho, r / eps_pri, s / eps_dual, mu, tau)
            if new_rho != rho:
                rho = new_rho
                rhs = rhs_at(rho)
        else:
            warnings.warn(f"RegularizedSolver: ADMM stopped at max_iterations={self.max_iterations} before "
                          "reaching the tolerances", GeodesiaWarning, stacklevel=3)
        self.last_iterations = it
        return u

    def all_pairs(self, *, max_iterations: int = 3000, tol: float = 1e-3, rho: float = 3.0,
                  adaptive: bool = True) -> np.ndarray:
        """(n, n) symmetric all-pairs regularised distances (Algorithm 2, symmetric all-pairs ADMM).

        Two copies X ≈ U and R ≈ Uᵀ of the matrix, each column an ADMM for one source against
        the Dirichlet-regularised objective, tied by the consensus U = max((X + Rᵀ)/2 + (H + Kᵀ)/2ρ₂, 0)
        with a zero diagonal (Theorem 6.2: the minimiser is symmetric). The u-steps factor
        (α + ρ₁)W_D + ρ₂M_V, starting from ρ₁ = ρ√A, ρ₂ = ρ/√A; with ``adaptive`` each penalty is
        balanced against its dual residual every 10 iterations (×2 when its primal residual is 10×
        the dual one, ÷2 in the opposite case; a refactorisation per change), else fixed. Stops
        when the consensus and gradient residuals fall below ``tol`` relative to U (a warning at the
        cap; root-mean-square residuals). Memory is about 20 n² doubles: meant for a few thousand vertices (refused above an
        estimate of the available memory). Dirichlet regulariser only; vertices on components are
        all treated as one problem (distances across components stay at the cap; mask them).
        """
        from .._memory import require_memory

        where = "RegularizedSolver.all_pairs"
        if self._W is not None:
            raise InputError(f"{where}: Algorithm 2 is for the Dirichlet regulariser")
        if self.mesh.n_components != 1:
            raise InputError(f"{where}: needs a connected mesh ({self.mesh.n_components} components)")
        G, D, L = self._G, self._D, self._L
        n, m2 = G.shape[1], G.shape[0]
        require_memory(8.0 * (8 * n * n + 4 * m2 * n), where, f"all pairs on {n} vertices",
                       "use pairwise_distances(method='regularized') row by row")
        a = self._vertex_area
        A = self._total_area
        rho1, rho2 = rho * np.sqrt(A), rho / np.sqrt(A)
        Mv = sp.diags(a)
        factors: dict = {}  # (ρ₁, ρ₂) -> factorisation of (α + ρ₁)W_D + ρ₂M_V, for this call only
        MP = 0.5 * np.repeat(a[:, None], n, axis=1)  # ½ A_V A_Vᵀ M_V⁻¹ = ½ a 1ᵀ
        X = np.zeros((n, n))
        R = np.zeros((n, n))
        U = np.zeros((n, n))
        Z = np.zeros((m2, n))
        Q = np.zeros((m2, n))
        Y = np.zeros((m2, n))
        S = np.zeros((m2, n))
        H = np.zeros((n, n))
        K = np.zeros((n, n))
        diag = np.arange(n)
        for it in range(1, max_iterations + 1):
            factor = _cached_factor(factors, (rho1, rho2), lambda: (self.alpha + rho1) * L + rho2 * Mv,
                                    self._backend_name)
            X = factor.solve(MP - D @ Y + rho1 * (D @ Z) - Mv @ H + rho2 * (Mv @ U))
            R = factor.solve(MP - D @ S + rho1 * (D @ Q) - Mv @ K + rho2 * (Mv @ U.T))
            GX, GR = G @ X, G @ R
            Z_old, Q_old = Z, Q
            Z = _project_columns(Y / rho1 + GX)
            Q = _project_columns(S / rho1 + GR)
            U_old = U
            U = np.maximum((H + K.T) / (2 * rho2) + (X + R.T) / 2, 0.0)
            U[diag, diag] = 0.0
            Y += rho1 * (GX - Z)
            S += rho1 * (GR - Q)
            H += rho2 * (X - U)
            K += rho2 * (R - U.T)
            # Root-mean-square residuals relative to U (the max is dominated by the pinned diagonal).
            scale = max(np.sqrt(np.mean(U ** 2)), 1e-300)
            primal = np.sqrt(0.5 * (np.mean((X - U) ** 2) + np.mean((R - U.T) ** 2))) / scale
            gradient = np.sqrt(0.5 * (np.mean((GX - Z) ** 2) + np.mean((GR - Q) ** 2)))
            change = np.sqrt(np.mean((U - U_old) ** 2)) / scale
            if primal < tol and gradient < tol and change < tol:
                break
            if adaptive and it % 10 == 0:  # residual balancing, each penalty against its dual residual
                dual1 = rho1 * np.sqrt(0.5 * (np.mean((Z - Z_old) ** 2) + np.mean((Q - Q_old) ** 2)))
                dual2 = rho2 * change * scale
                primal2 = primal * scale
                rho1, rho2 = _balanced(rho1, gradient, dual1), _balanced(rho2, primal2, dual2)
        else:
            warnings.warn(f"{where}: stopped at max_iterations={max_iterations} before reaching tol={tol}",
                          GeodesiaWarning, stacklevel=2)
        self.last_iterations = it
        out = np.full((self.mesh.n_vertices, self.mesh.n_vertices), np.inf)
        out[np.ix_(self._active, self._active)] = U
        return out


def _balanced(rho: float, primal: float, dual: float, mu: float = 10.0, tau: float = 2.0) -> float:
    """Residual balancing (Boyd et al. 2011, §3.4.1): ρ·τ when the primal residual exceeds μ times
    the dual one, ρ/τ in the opposite case, else ρ."""
    if primal > mu * dual:
        return rho * tau
    if dual > mu * primal:
        return rho / tau
    return rho


def _cached_factor(cache: dict, key, matrix, backend: str):
    """The factorisation of ``matrix()`` under ``key`` in ``cache``, built on first use."""
    if key not in cache:
        cache[key] = factorize(matrix().tocsc(), backend)
    return cache[key]


def _project_columns(v: np.ndarray) -> np.ndarray:
    """Per face (pairs of rows) and per column, the projection onto the unit disc."""
    g = v.reshape(-1, 2, v.shape[1])
    return (g / _disc_scale(g[:, 0], g[:, 1])[:, None, :]).reshape(v.shape)


def _project(v: np.ndarray) -> np.ndarray:
    """Per face (pairs of rows), the projection onto the unit disc."""
    g = v.reshape(-1, 2)
    return (g / _disc_scale(g[:, 0], g[:, 1])[:, None]).reshape(-1)


def _disc_scale(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """max(|(a, b)|, 1): dividing by it projects onto the unit disc (in-place ufuncs: all-pairs
    ADMM runs it over every face and column each iteration)."""
    n2 = a * a
    n2 += b * b
    np.maximum(n2, 1.0, out=n2)
    return np.sqrt(n2, out=n2)
