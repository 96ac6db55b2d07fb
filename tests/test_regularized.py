"""Regularized geodesic distances (ADMM): constraints, convergence in α, smoothness, uniqueness."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

import geodesia as gd
from conftest import fin, shared_mesh_path, two_components


def grad_norms(solver, d):
    g = (solver._G @ d[solver._active]).reshape(-1, 2)
    return np.hypot(g[:, 0], g[:, 1])


def test_constraint_holds_and_sources_are_zero():
    m = gd.examples.plane_grid(21, 21, jitter=0.3, seed=2)
    solver = gd.RegularizedSolver(m, alpha=0.02, rel_tol=1e-3)
    d = solver.distance([0, 440])
    assert d[0] == 0 and d[440] == 0 and np.all(d >= 0)
    assert grad_norms(solver, d).max() < 1.05  # |∇u| ≤ 1 up to the ADMM tolerance


def test_error_decreases_as_alpha_goes_to_zero():
    m = gd.examples.plane_grid(25, 25, jitter=0.3, seed=1)
    s = 12 * 25 + 12
    truth = m.analytic_distance(s)
    errs = [np.abs(gd.RegularizedSolver(m, alpha=a, rel_tol=1e-3).distance(s) - truth).mean() for a in (0.3, 0.1, 0.03)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 0.03 * truth.max()


def test_larger_alpha_is_smoother():
    m = gd.examples.icosphere(3)
    L, _ = gd.operators.laplacian(m)
    energy = []
    for a in (0.0, 0.1, 0.5):
        d = gd.RegularizedSolver(m, alpha=a, rel_tol=1e-3).distance(0)
        energy.append(float(d @ (L @ d)))
    # The field itself gets smaller and flatter as α grows (the Dirichlet term pulls it down).
    assert energy[0] > energy[1] > energy[2]


def test_unique_minimiser_from_different_starts():
    m = gd.examples.plane_grid(15, 15, jitter=0.2)
    a = gd.RegularizedSolver(m, alpha=0.05, rel_tol=1e-3, warm_start=True).distance(7)
    b = gd.RegularizedSolver(m, alpha=0.05, rel_tol=1e-3, warm_start=False).distance(7)
    assert np.abs(a - b).max() < 1e-2 * a.max()


@pytest.mark.parametrize("side", [9, 105])  # 128 faces on one thread; 21,632 split between two
def test_fused_step_matches_the_sparse_operators(side):
    """The C++ z/y step equals the textbook formulas written with G and D = GᵀA."""
    from geodesia import _core
    from geodesia.distance.regularized import _project

    rng = np.random.default_rng(0)
    m = gd.examples.plane_grid(side, side, jitter=0.3, seed=4)
    m = gd.TriangleMesh(m.vertices, m.faces[rng.permutation(m.n_faces)])  # the step sorts them
    solver = gd.RegularizedSolver(m)
    assert np.any(solver._step_order != np.arange(m.n_faces))
    u = rng.random(m.n_vertices) * 3
    z0, y0 = rng.normal(size=2 * m.n_faces), rng.normal(size=2 * m.n_faces)
    rho, relax = 0.7, 1.7
    gu = solver._G @ u
    hat = relax * gu + (1 - relax) * z0
    z_ref = _project(hat + y0 / rho)
    y_ref = y0 + rho * (hat - z_ref)
    o = solver._step_order  # the step's faces are sorted
    z, y = z0.reshape(-1, 2)[o].reshape(-1), y0.reshape(-1, 2)[o].reshape(-1)
    z_ref, y_ref = z_ref.reshape(-1, 2)[o].reshape(-1), y_ref.reshape(-1, 2)[o].reshape(-1)
    Dz_old = solver._D @ z0
    Dz, Dy = Dz_old.copy(), np.zeros(m.n_vertices)
    b_rhs, rhs = rng.random(m.n_vertices), np.full(m.n_vertices, np.nan)  # the next right-hand side, 0.3·(b − Dy + ρDz)
    primal2, gradient2, z2, change2, dy2 = solver._step(u, rho, relax, z, y, Dz, Dy, b_rhs, 0.3, rhs)
    assert np.allclose(z, z_ref, atol=1e-13) and np.allclose(y, y_ref, atol=1e-13)
    assert np.allclose(rhs, 0.3 * (b_rhs - Dy + rho * Dz), rtol=0, atol=1e-14)
    area, b = solver._area.reshape(-1, 2)[o].reshape(-1), solver._vertex_area
    gu = gu.reshape(-1, 2)[o].reshape(-1)
    unsorted = np.empty_like(o)
    unsorted[o] = np.arange(len(o))
    for got, ref in ((Dz, z_ref), (Dy, y_ref)):
        assert np.allclose(got, solver._D @ ref.reshape(-1, 2)[unsorted].reshape(-1), atol=1e-12)
    assert np.isclose(primal2, area @ (gu - z_ref) ** 2) and np.isclose(gradient2, area @ gu ** 2)
    assert np.isclose(z2, area @ z_ref ** 2)
    assert np.isclose(change2, np.sum((Dz - Dz_old) ** 2 / b)) and np.isclose(dy2, np.sum(Dy ** 2 / b))
    assert np.all(np.hypot(*z.reshape(-1, 2).T) <= 1 + 1e-15)
    faces = np.ascontiguousarray(m.faces, dtype=np.int64)
    grads, fw, vw = np.zeros((m.n_faces, 3, 2)), np.ones(m.n_faces), np.ones(m.n_vertices)
    bad = faces.copy()
    bad[3, 1] = m.n_vertices
    with pytest.raises(ValueError, match="out of range"):
        _core.AdmmGradientStep(bad, grads, fw, vw)
    with pytest.raises(ValueError, match="not positive"):
        _core.AdmmGradientStep(faces, grads, fw, np.zeros(m.n_vertices))
    with pytest.raises(ValueError, match="disagree"):
        _core.AdmmGradientStep(faces, grads[1:], fw, vw)
    step = _core.AdmmGradientStep(faces, grads, fw, vw)
    with pytest.raises(ValueError, match="rho"):
        step(u, 0.0, relax, z, y, Dz, Dy)
    with pytest.raises(ValueError, match="disagree"):
        step(u, rho, relax, z[:-2].copy(), y, Dz, Dy)
    with pytest.raises(ValueError, match="different"):
        step(u, rho, relax, z, z, Dz, Dy)
    with pytest.raises(TypeError):  # a converted copy would take the in-place update, silently
        step(u, rho, relax, z.astype(np.float32), y, Dz, Dy)
    with pytest.raises(ValueError, match="together"):
        step(u, rho, relax, z, y, Dz, Dy, b_rhs)
    with pytest.raises(ValueError, match="shape"):
        step(u, rho, relax, z, y, Dz, Dy, b_rhs, 1.0, rhs[:-1].copy())
    with pytest.raises(ValueError, match="own"):
        step(u, rho, relax, z, y, Dz, Dy, b_rhs, 1.0, Dy)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_step_after_fork_runs_without_the_parents_helper_thread():
    """The step's second thread lives in the process that started it: a forked child (which has
    no such thread) runs the whole pass itself instead of waiting for it."""
    import multiprocessing

    global _FORKED_SOLVER
    _FORKED_SOLVER = gd.RegularizedSolver(gd.examples.plane_grid(105, 105))  # two threads
    d = _FORKED_SOLVER.distance(0)  # starts the helper thread in this process
    with multiprocessing.get_context("fork").Pool(1) as pool:  # the child inherits the solver
        child = pool.apply_async(_distance_in_forked_child, (0,)).get(timeout=60)
    np.testing.assert_allclose(child, d, rtol=1e-8, atol=1e-8)  # one thread sums in another order


_FORKED_SOLVER = None


def _distance_in_forked_child(source):
    return _FORKED_SOLVER.distance(source)


def test_face_order_does_not_change_the_result():
    m = gd.examples.icosphere(3)
    shuffled = gd.TriangleMesh(m.vertices, m.faces[np.random.default_rng(1).permutation(m.n_faces)])
    a = gd.RegularizedSolver(m, alpha=0.05, laplacian="cotan").distance(5)
    b = gd.RegularizedSolver(shuffled, alpha=0.05, laplacian="cotan").distance(5)
    assert np.abs(a - b).max() < 1e-6 * a.max()  # rounding only (a wrong face order is off by O(1))


def test_default_tolerances_stop_near_the_minimiser():
    """ρ balances the residuals relative to their tolerances: stopping at the reference tolerances
    lands close to the converged minimiser (balancing the raw residuals stopped 1.3 % away here,
    in as many iterations; on armadillo it needed 407 instead of 44)."""
    m = gd.examples.plane_grid(61, 61, jitter=0.3, seed=1)
    solver = gd.RegularizedSolver(m, alpha=0.01 * m.diagonal)
    d = solver.distance(0)
    assert solver.last_iterations <= 40
    tight = gd.RegularizedSolver(m, alpha=0.01 * m.diagonal, rel_tol=1e-5, abs_tol=1e-10, max_iterations=4000)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        ref = tight.distance(0)
    assert np.abs(d - ref).mean() < 0.005 * ref.max()


@pytest.mark.parametrize("name", ["spot.obj", "armadillo.obj"])
def test_shared_meshes_converge_within_200_iterations(name):
    """The issue's target at the reference tolerances; armadillo was the slow one (400–770)."""
    m = gd.load(shared_mesh_path(name))
    for alpha in (0.0, 0.01 * m.diagonal):
        solver = gd.RegularizedSolver(m, alpha=alpha)
        d = solver.distance(0)
        assert solver.last_iterations <= 200
        assert d[0] == 0 and np.all(np.isfinite(d)) and np.all(d >= 0)


def test_more_accurate_than_heat_on_a_real_mesh_and_where_not():
    """At α = 0.01·diag the regularised distance is closer to exact than the heat method's on
    fertility (0.89 % against 1.24 % of the largest distance); on the smooth analytic meshes it is
    not: there its α → 0 limit, the largest piecewise-linear u with |∇u| ≤ 1 per face, sits below
    the exact distance by an O(h) floor about twice the heat method's error (measured, kept as a
    bound so that a change of either shows)."""
    m = gd.load(shared_mesh_path("fertility.off"))
    exact = gd.ExactSolver(m).distance(0)
    err = lambda d: np.abs(d - exact).mean() / exact.max()  # noqa: E731
    assert err(gd.RegularizedSolver(m, alpha=0.01 * m.diagonal).distance(0)) < 0.85 * err(gd.HeatSolver(m).distance(0))
    ico = gd.examples.icosphere(4)
    exact = gd.ExactSolver(ico).distance(0)
    regularized = err(gd.RegularizedSolver(ico, alpha=0.003 * ico.diagonal, rel_tol=1e-3).distance(0))
    heat = err(gd.HeatSolver(ico).distance(0))
    assert heat < regularized < 3 * heat  # measured 0.39 % and 0.90 %


@pytest.mark.parametrize("case", ["plane", "cylinder", "icosphere"])
def test_source_disc_beats_the_heat_method_as_alpha_goes_to_zero(case):
    """With the bound relaxed on a 5h geodesic disc around the source (to |∇(I d)| of the exact
    distance there), the error falls with α and ends below the heat method's on the analytic
    meshes, which the paper's discretisation does not (measured at α = 0: plane 0.45 % against
    heat's 0.94 %, cylinder 0.44 % against 0.74 %, icosphere 0.20 % against 0.39 %; without the
    disc 1.8 %, 1.5 %, 0.9 %)."""
    m, src = {"plane": (gd.examples.plane_grid(41, 41, jitter=0.2), 20 * 41 + 20),
              "cylinder": (gd.examples.cylinder(64, 17), 0),
              "icosphere": (gd.examples.icosphere(4), 0)}[case]
    exact = gd.ExactSolver(m).distance(src)
    err = lambda d: np.abs(d - exact).mean() / exact.max()  # noqa: E731
    heat = err(gd.HeatSolver(m).distance(src))
    errors = []
    for alpha in (0.05, 0.01, 0.0):
        solver = gd.RegularizedSolver(m, alpha=alpha * m.diagonal, source_disc=5, rel_tol=1e-3)
        d = solver.distance(src)
        assert d[src] == 0 and np.all(np.isfinite(d))
        errors.append(err(d))
    assert errors[0] >= errors[1] * 0.98 and errors[1] >= errors[2] * 0.98 and errors[0] > errors[2]
    assert errors[2] < 0.8 * heat
    plain = err(gd.RegularizedSolver(m, alpha=0.0, rel_tol=1e-3).distance(src))
    assert plain > heat > errors[2]  # the paper's floor, and the disc below the heat method


def test_source_disc_bounds_only_the_disc_faces():
    m = gd.examples.plane_grid(21, 21, jitter=0.3, seed=2)
    solver = gd.RegularizedSolver(m, alpha=0.0, source_disc=3, rel_tol=1e-3)
    d = solver.distance(220)
    step, bound = solver._disc_relaxation(220)
    relaxed = np.zeros(m.n_faces, dtype=bool)
    relaxed[solver._step_order[bound > 1]] = True
    g = grad_norms(solver, d)
    assert relaxed.any() and relaxed.sum() < 0.05 * m.n_faces
    assert g[~relaxed].max() < 1.05  # the paper's bound outside the disc
    exact = gd.ExactSolver(m).distance(220)
    assert np.all(d <= exact + 0.02 * exact.max())  # the disc lets u reach, not pass, the exact distance
    with pytest.raises(gd.InputError, match="source_disc"):
        gd.RegularizedSolver(m, source_disc=-1)
    with pytest.raises(gd.InputError, match="source_disc"):
        gd.RegularizedSolver(m, source_disc=float("nan"))
    with pytest.raises(gd.MeshError, match="source_disc=2.*manifold"):  # an edge with three faces
        gd.RegularizedSolver(fin(), source_disc=2)
    assert np.all(np.isfinite(gd.RegularizedSolver(fin()).distance(0)))  # without the disc it runs


def test_components_without_source_and_options():
    d = gd.RegularizedSolver(two_components()).distance(0)
    assert np.all(np.isinf(d[4:])) and np.all(np.isfinite(d[:4]))
    m = gd.examples.plane_grid(5, 5)
    with pytest.raises(gd.InputError, match="alpha"):
        gd.RegularizedSolver(m, alpha=-1)
    with pytest.warns(gd.GeodesiaWarning, match="max_iterations"):
        gd.RegularizedSolver(m, max_iterations=1, rel_tol=1e-9, abs_tol=1e-12, warm_start=False).distance(0)
    assert gd.distance(m, 0, method="regularized", alpha=0.01).shape == (25,)


def test_vector_field_alignment_stretches_the_distance_along_the_field():
    mesh = gd.examples.plane_grid(31, 31)
    src = 15 * 31 + 15
    P = mesh.vertices[:, :2] - mesh.vertices[src, :2]
    along = int(np.argmin(np.abs(P[:, 0] - 0.3) + np.abs(P[:, 1])))   # 0.3 along x
    across = int(np.argmin(np.abs(P[:, 1] - 0.3) + np.abs(P[:, 0])))  # 0.3 along y
    field = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))
    plain = gd.RegularizedSolver(mesh, alpha=0.05).distance(src)
    aligned = gd.RegularizedSolver(mesh, alpha=0.05, regularizer="vector_field", field=field, beta=20.0).distance(src)
    assert plain[across] / plain[along] == pytest.approx(1.0, rel=1e-6)  # isotropic by symmetry
    assert aligned[across] / aligned[along] < 0.6  # gradients across x cost 21x: u grows slowly along y
    assert aligned[src] == 0
    # beta = 0 is the Dirichlet energy on the mesh's own faces.
    same = gd.RegularizedSolver(mesh, alpha=0.05, regularizer="vector_field", field=field, beta=0.0).distance(src)
    np.testing.assert_allclose(same, gd.RegularizedSolver(mesh, alpha=0.05, laplacian="cotan").distance(src),
                               rtol=1e-6, atol=1e-9)


def test_hessian_energy_converges_as_alpha_shrinks_and_smooths_as_it_grows():
    mesh = gd.examples.plane_grid(31, 31, jitter=0.2)
    src = 15 * 31 + 15
    d = mesh.analytic_distance(src)
    errors, energies = [], []
    for alpha in (1e-2, 1e-3, 1e-4):
        solver = gd.RegularizedSolver(mesh, alpha=alpha, regularizer="hessian")
        u = solver.distance(src)
        assert u[src] == 0 and np.all(np.isfinite(u))
        errors.append(np.abs(u - d).mean() / d.mean())
        energies.append(float(u @ (solver._W @ u)))
    assert errors[0] > errors[1] > errors[2] and errors[2] < 0.05
    assert energies[0] < energies[1] < energies[2]  # more regularisation, smaller Hessian energy


def test_regularizer_options_are_checked():
    mesh = gd.examples.icosphere(1)
    with pytest.raises(gd.InputError, match="regularizer"):
        gd.RegularizedSolver(mesh, regularizer="tv")
    with pytest.raises(gd.InputError, match="field"):
        gd.RegularizedSolver(mesh, regularizer="vector_field")
    with pytest.raises(gd.InputError, match="cotan"):
        gd.RegularizedSolver(mesh, regularizer="vector_field", field=np.ones((mesh.n_faces, 3)),
                             laplacian="intrinsic_delaunay")
    with pytest.raises(gd.InputError, match="normal to the face|zero"):
        gd.RegularizedSolver(mesh, regularizer="vector_field", field=np.zeros((mesh.n_faces, 3)))


def test_all_pairs_is_symmetric_and_matches_the_single_source_rows():
    mesh = gd.examples.icosphere(2)
    solver = gd.RegularizedSolver(mesh, alpha=0.01)
    U = solver.all_pairs()
    assert solver.last_iterations < 3000
    np.testing.assert_array_equal(U, U.T)  # Theorem 6.2
    assert np.all(np.diag(U) == 0) and np.all(U >= 0)
    rows = np.stack([solver.distance(i) for i in range(0, mesh.n_vertices, 20)])
    assert np.abs(U[::20] - rows).mean() / rows.mean() < 0.05  # both stop at ADMM tolerances
    exact = gd.pairwise_distances(mesh, list(range(0, mesh.n_vertices, 20)), method="exact")
    assert np.abs(U[::20] - exact).mean() / exact.mean() < 0.08


def test_all_pairs_guards(monkeypatch):
    mesh = gd.examples.icosphere(1)
    with pytest.raises(gd.InputError, match="Dirichlet"):
        gd.RegularizedSolver(mesh, regularizer="hessian").all_pairs()
    import geodesia._memory as memory

    monkeypatch.setattr(memory, "available_bytes", lambda: 1000)
    with pytest.raises(gd.InputError, match="GiB"):
        gd.RegularizedSolver(mesh).all_pairs()


def test_all_pairs_adaptive_penalties_recover_from_a_poor_start():
    m = gd.examples.icosphere(2)
    with warnings.catch_warnings():
        warnings.simplefilter("error", gd.GeodesiaWarning)  # adaptive: converges, no cap warning
        solver = gd.RegularizedSolver(m, alpha=0.01)
        U = solver.all_pairs(rho=0.3, max_iterations=2500)
    assert solver.last_iterations < 2500
    np.testing.assert_array_equal(U, U.T)
    fixed = gd.RegularizedSolver(m, alpha=0.01)
    with pytest.warns(gd.GeodesiaWarning, match="max_iterations"):
        fixed.all_pairs(rho=0.3, max_iterations=2500, adaptive=False)


def test_non_finite_solve_raises_at_once():
    """The ADMM loop skips the per-solve NaN scan; a bad solve is still caught on its first
    iteration (through the step's norms), not after max_iterations."""
    m = gd.examples.icosphere(2)
    solver = gd.RegularizedSolver(m, alpha=0.01, warm_start=False, max_iterations=2000)
    calls = []
    good = solver._factor._solve

    def bad(b):  # the loop's solves (one right-hand side); the Schur pieces' stay good
        x = good(b)
        if b.ndim == 1:
            calls.append(1)
            x[3] = np.nan
        return x

    solver._factor._solve = bad
    with pytest.raises(gd.SolverError, match="RegularizedSolver: the .* solves produced non-finite"):
        solver.distance(0)
    assert len(calls) == 1  # the first iteration's
