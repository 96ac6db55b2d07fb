"""Regularized geodesic distances (ADMM): constraints, convergence in α, smoothness, uniqueness."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd
from conftest import two_components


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


def test_components_without_source_and_options():
    d = gd.RegularizedSolver(two_components()).distance(0)
    assert np.all(np.isinf(d[4:])) and np.all(np.isfinite(d[:4]))
    m = gd.examples.plane_grid(5, 5)
    with pytest.raises(gd.InputError, match="alpha"):
        gd.RegularizedSolver(m, alpha=-1)
    with pytest.warns(gd.GeodesiaWarning, match="max_iterations"):
        gd.RegularizedSolver(m, max_iterations=1, rel_tol=1e-9, abs_tol=1e-12, warm_start=False).distance(0)
    assert gd.distance(m, 0, method="regularized", alpha=0.01).shape == (25,)
