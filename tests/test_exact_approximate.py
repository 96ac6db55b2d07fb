"""The approximate (window-merging) mode of the exact solver: |d − d*| ≤ ε·d* against the exact
solver (itself exact to 1e-12 on developable meshes), on analytic examples and shared meshes."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd
from conftest import shared_mesh_path, two_components

EPSILONS = (1e-2, 1e-3, 1e-4)


def relative_error(approx: np.ndarray, exact: np.ndarray) -> float:
    assert np.array_equal(np.isinf(approx), np.isinf(exact))
    ok = np.isfinite(exact) & (exact > 0)
    return float(np.max(np.abs(approx[ok] - exact[ok]) / exact[ok]))


@pytest.mark.parametrize("make", [
    lambda: gd.examples.plane_grid(31, 31, jitter=0.4, seed=2), lambda: gd.examples.cylinder(48, 12),
    lambda: gd.examples.cone(48, 12), lambda: gd.examples.plane_with_hole(26), lambda: gd.examples.icosphere(4),
    lambda: gd.examples.torus()])
def test_within_epsilon_of_exact_on_examples(make):
    m = make()
    exact = gd.ExactSolver(m)
    for s in (0, m.n_vertices // 3):
        d_star = exact.distance(s)
        for eps in EPSILONS:
            approx = gd.ExactSolver(m, epsilon=eps)
            assert relative_error(approx.distance(s), d_star) <= eps
    if m.analytic_is_exact:  # and against the closed form itself
        d = gd.ExactSolver(m, epsilon=1e-3).distance(0)
        ok = d > 0
        assert np.max(np.abs(d[ok] / m.analytic_distance(0)[ok] - 1)) <= 1e-3


def test_merging_happens_and_cuts_windows():
    m = gd.examples.icosphere(5)
    exact = gd.ExactSolver(m, threads=1)  # one thread: window counts are then deterministic
    d_star = exact.distance(0)
    counts = []
    for eps in EPSILONS:
        s = gd.ExactSolver(m, epsilon=eps, threads=1)
        assert relative_error(s.distance(0), d_star) <= eps
        assert s.last_merges > 0
        counts.append(s.last_windows)
    # Coarser ε merges more (0.36 / 0.36 / 0.39 of the exact sweep's windows when measured).
    assert counts[0] <= counts[1] < counts[2] < 0.5 * exact.last_windows


def test_multi_source_face_points_max_distance_and_targets():
    m = gd.examples.torus(48, 16)
    src = [0, gd.SurfacePoint(400, [0.2, 0.3, 0.5]), 700]
    exact, approx = gd.ExactSolver(m), gd.ExactSolver(m, epsilon=1e-3)
    d_star, d = exact.propagate(src), approx.propagate(src)
    assert relative_error(d.distance, d_star.distance) <= 1e-3
    # Labels agree away from the Voronoi boundaries (where the distances nearly tie).
    gap = np.abs(d_star.distance[:, None] - np.stack([exact.distance(s) for s in src], 1)).min(1)
    second = np.sort(np.stack([exact.distance(s) for s in src], 1), 1)
    clear = (second[:, 1] - second[:, 0]) > 2e-3 * second[:, 1]
    assert np.all(gap < 1e-9) and np.array_equal(d.nearest_source[clear], d_star.nearest_source[clear])
    R = 0.5 * np.max(d_star.distance)
    limited = approx.distance(src, max_distance=R)
    inside = d_star.distance < 0.95 * R
    assert np.all(np.isfinite(limited[inside])) and np.all(np.isinf(limited[d_star.distance > 1.05 * R]))
    targets = [5, 300, 600]
    near = approx.distance(0, targets=targets)
    full = exact.distance(0)
    np.testing.assert_allclose(near[targets], full[targets], rtol=1e-3)


def test_components_stay_inf_and_bad_epsilon_is_refused():
    m = two_components()
    d = gd.ExactSolver(m, epsilon=1e-2).distance(0)
    assert np.all(np.isfinite(d[:4])) and np.all(np.isinf(d[4:]))
    for bad in (-1e-3, 1.0, float("nan"), "0.1"):
        with pytest.raises(gd.InputError, match="epsilon"):
            gd.ExactSolver(m, epsilon=bad)
    solver = gd.ExactSolver(gd.examples.icosphere(2), epsilon=1e-2)
    solver.distance(0)
    with pytest.raises(gd.InputError, match="epsilon=0"):
        solver.path_to(5)
    # The functional form passes epsilon to the solver.
    np.testing.assert_allclose(gd.distance(gd.examples.icosphere(2), 0, method="exact", epsilon=1e-2),
                               solver.distance(0))


@pytest.mark.parametrize("name", ["spot.obj", "fandisk.obj", "stanford-bunny.obj"])
def test_within_epsilon_on_shared_meshes(name):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = gd.load(shared_mesh_path(name))
    exact = gd.ExactSolver(m)
    d_star = exact.distance(0)
    for eps in (1e-2, 1e-3):
        s = gd.ExactSolver(m, epsilon=eps)
        assert relative_error(s.distance(0), d_star) <= eps
        if name == "stanford-bunny.obj" and eps == 1e-2:
            assert s.last_windows < 0.3 * exact.last_windows  # (0.12 measured)
