"""The heat method: convergence to analytic distances, options, sources, batches, robustness, peers."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import geodesia as gd
from conftest import fin, shared_mesh_path, two_components


def rel_errors(d, truth):
    err = np.abs(d - truth)
    return err.mean() / truth.max(), err.max() / truth.max()


@pytest.mark.parametrize("boundary", ["neumann", "average"])
def test_plane_error_decreases_under_refinement(boundary):
    """Observed order with t = h² on jittered planes: about 0.55 (average) to 0.7 (Neumann)."""
    errors, hs = [], []
    for n in (9, 17, 33, 65, 129):
        m = gd.examples.plane_grid(n, n, jitter=0.3, seed=1)
        s = (n // 2) * n + n // 2
        errors.append(rel_errors(gd.HeatSolver(m, boundary=boundary).distance(s), m.analytic_distance(s))[0])
        hs.append(m.mean_edge_length)
    order = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert order > 0.45, f"observed order {order:.2f}"
    assert errors[-1] < errors[0] / 4 and errors[-1] < 0.005


def test_sphere_error_tightens_with_subdivision():
    errs = [rel_errors(gd.HeatSolver(m).distance(0), m.analytic_distance(0))[0]
            for m in (gd.examples.icosphere(k) for k in (2, 3, 4))]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.006


@pytest.mark.parametrize("make", [lambda: gd.examples.cylinder(24, 9), lambda: gd.examples.cone(24, 8),
                                  lambda: gd.examples.plane_with_hole(26)])
def test_developable_and_holed_meshes(make):
    m = make()
    s = m.n_vertices // 2
    mean, _ = rel_errors(gd.HeatSolver(m).distance(s), m.analytic_distance(s))
    assert mean < 0.03


def test_boundary_average_beats_neumann_and_dirichlet_on_a_plane():
    m = gd.examples.plane_grid(25, 25, jitter=0.2)
    s = 0  # a corner: boundary effects are strongest
    truth = m.analytic_distance(s)
    errs = {b: rel_errors(gd.HeatSolver(m, boundary=b).distance(s), truth)[0] for b in ("neumann", "dirichlet", "average")}
    assert errs["average"] <= min(errs["neumann"], errs["dirichlet"]) * 1.05
    with pytest.raises(gd.InputError, match="boundary"):
        gd.HeatSolver(m, boundary="robin")


def test_intrinsic_delaunay_beats_cotan_on_slivers():
    m = gd.examples.plane_grid(30, 30, jitter=0.95, seed=3)
    s = 15 * 30 + 15
    truth = m.analytic_distance(s)
    cot = rel_errors(gd.HeatSolver(m, laplacian="cotan").distance(s), truth)[0]
    idt = rel_errors(gd.HeatSolver(m, laplacian="intrinsic_delaunay").distance(s), truth)[0]
    assert idt < cot


def test_complaint_cases_improve_with_refinement():
    """A unit right triangle gives √2/2 (not 1) at its other corners: inherent to one linear face;
    refinement (solving on the subdivided mesh) removes it."""
    tri = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    coarse = gd.HeatSolver(tri).distance(0)
    np.testing.assert_allclose(coarse[1:], np.sqrt(0.5), rtol=1e-9)
    fine = gd.HeatSolver(tri, refine=4).distance(0)
    assert np.all(np.abs(fine[1:] - 1) < 0.02)
    square = gd.TriangleMesh([[0, 0, 0], [100, 0, 0], [100, 100, 0], [0, 100, 0]], [[0, 1, 2], [0, 2, 3]])
    d = gd.HeatSolver(square, refine=5).distance(0)
    assert abs(d[2] - 100 * np.sqrt(2)) < 2 and np.all(np.abs(d[[1, 3]] - 100) < 6)


def test_multi_source_is_min_within_method_error():
    m = gd.examples.icosphere(4)
    solver = gd.HeatSolver(m)
    both = solver.distance([0, 100])
    single = np.minimum(solver.distance(0), solver.distance(100))
    assert np.abs(both - single).mean() < 0.01 * single.max()
    truth = np.minimum(m.analytic_distance(0), m.analytic_distance(100))
    assert rel_errors(both, truth)[0] < 0.01


def test_face_point_sources():
    m = gd.examples.plane_grid(33, 33)
    p = gd.SurfacePoint(700, [0.2, 0.5, 0.3])
    d = gd.HeatSolver(m).distance(p)
    assert rel_errors(d, m.analytic_distance(p))[0] < 0.01
    # The solved field is 0 at the point itself (interpolated from its face's corners).
    assert abs(np.array([0.2, 0.5, 0.3]) @ d[m.faces[700]]) < 0.03


def test_curve_source():
    """Distance to a straight segment across a plane: the distance to the line x = 0.5."""
    m = gd.examples.plane_grid(33, 33)
    column = [j * 33 + 16 for j in range(33)]
    path = gd.geodesic_path(m, column[0], column[-1], method="graph")
    assert np.allclose(path.points[:, 0], 0.5)
    d = gd.HeatSolver(m).distance(path)
    truth = np.abs(m.vertices[:, 0] - 0.5)
    assert np.abs(d - truth).mean() < 0.01
    assert np.all(d[column] == 0)


def test_batch_equals_single_queries():
    m = gd.examples.torus(24, 12)
    solver = gd.HeatSolver(m)
    sources = [0, 5, [7, 9], gd.SurfacePoint(3, [0.3, 0.3, 0.4])]
    batch = solver.distance_batch(sources)
    assert batch.shape == (4, m.n_vertices)
    for row, s in zip(batch, sources):
        np.testing.assert_allclose(row, solver.distance(s), rtol=1e-10, atol=1e-12)
    with pytest.raises(gd.InputError, match="empty"):
        solver.distance_batch([])


def test_components_without_source_are_inf_and_unreferenced_too():
    d = gd.HeatSolver(two_components()).distance(0)
    assert np.all(np.isfinite(d[:4])) and np.all(np.isinf(d[4:]))
    lonely = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [5, 5, 5]], [[0, 1, 2], [1, 3, 2]])
    d = gd.HeatSolver(lonely).distance(0)
    assert np.isinf(d[4]) and not np.isnan(d).any()
    assert gd.HeatSolver(lonely).distance(4).tolist() == [np.inf] * 4 + [0.0]


def test_non_manifold_and_degenerate_meshes_work():
    d = gd.HeatSolver(fin()).distance(2)
    assert np.all(np.isfinite(d)) and d[2] == 0
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [1, 1, 0]]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        m = gd.TriangleMesh(v, [[0, 1, 2], [1, 4, 2], [0, 3, 1]])
    d = gd.HeatSolver(m).distance(0)  # mollified intrinsic Delaunay copes
    assert np.all(np.isfinite(d)) and not np.isnan(d).any()
    with pytest.raises(gd.MeshError, match="face 2"):
        gd.HeatSolver(m, laplacian="cotan")


def test_options_are_validated():
    m = gd.examples.plane_grid(5, 5)
    for bad in (dict(t=-1.0), dict(t_coef=0), dict(laplacian="robust"), dict(backend="magic"), dict(refine=-1)):
        with pytest.raises(gd.InputError):
            gd.HeatSolver(m, **bad)
    with pytest.raises(gd.InputError, match="takes no option max_distance"):
        gd.distance(m, 0, method="heat", max_distance=1.0)
    assert gd.distance(m, 0, method="heat", t_coef=2.0).shape == (25,)


@pytest.mark.parametrize("backend", gd.linalg.available_backends())
def test_every_installed_backend_agrees(backend):
    m = gd.examples.icosphere(3)
    ref = gd.HeatSolver(m, backend="superlu").distance(0)
    s = gd.HeatSolver(m, backend=backend)
    assert s.backend == backend
    np.testing.assert_allclose(s.distance(0), ref, rtol=1e-7, atol=1e-9)


def test_auto_backend_factorises_first():
    m = gd.examples.plane_with_hole()
    assert gd.HeatSolver(m).backend == gd.linalg.available_backends(gd.linalg.FACTOR_FIRST)[0]
    assert gd.HeatSolver(m, backend="superlu").backend == "superlu"


def _sphere_with_hole():
    ico = gd.examples.icosphere(3)
    return gd.TriangleMesh(ico.vertices, ico.faces[1:])  # 3 boundary vertices: one CVXOPT factor


@pytest.mark.parametrize("backend", gd.linalg.available_backends())
@pytest.mark.parametrize("boundary", ["average", "dirichlet", "neumann"])
@pytest.mark.parametrize("make", [gd.examples.plane_with_hole, _sphere_with_hole])
def test_every_backend_agrees_with_boundary(backend, boundary, make):
    """Meshes with boundary: the Dirichlet heat system is the interior block of the Neumann one
    (one factor for both on CVXOPT where few vertices are on the boundary)."""
    m = make()
    ref = gd.HeatSolver(m, backend="superlu", boundary=boundary).distance_batch([0, 7])
    s = gd.HeatSolver(m, backend=backend, boundary=boundary)
    np.testing.assert_allclose(s.distance_batch([0, 7]), ref, rtol=1e-7, atol=1e-9)
    if boundary != "neumann":  # 120 of 660 on the plane's boundary: two factorisations pay there
        assert s._heat.shared == (backend == "cvxopt" and make is _sphere_with_hole)


def _spd(n, dominant, seed=0):
    import scipy.sparse as sp

    rng = np.random.default_rng(seed)
    if dominant:  # a path-graph Laplacian plus a mass: strictly diagonally dominant
        lap = sp.diags([-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
        return (lap + sp.diags(rng.random(n) + 0.1)).tocsc()
    R = sp.random(n, n, density=0.05, random_state=seed)
    return (R @ R.T + 0.05 * sp.eye(n)).tocsc()  # SPD, not diagonally dominant: supernodal


@pytest.mark.parametrize("backend", gd.linalg.available_backends())
@pytest.mark.parametrize("dominant", [True, False])
@pytest.mark.parametrize("n_outer", [7, 400])
def test_nested_factor_solves_the_matrix_and_its_block(backend, dominant, n_outer):
    import scipy.sparse as sp

    n = 600
    A = _spd(n, dominant)
    rng = np.random.default_rng(1)
    inner = np.sort(rng.permutation(n)[: n - n_outer])
    f = gd.linalg.factorize_nested(A, inner, backend)
    # Simplicial (dominant) factors share below k² ≤ 4n, supernodal ones up to 1000 left out.
    assert f.backend == backend and f.shared == (backend == "cvxopt" and (n_outer == 7 or not dominant))
    B = rng.normal(size=(n, 3))
    x, y = f.solve_both(B)
    np.testing.assert_allclose(A @ x, B, atol=1e-9)
    block = A[inner][:, inner]
    np.testing.assert_allclose(block @ y[inner], B[inner], atol=1e-9)
    assert np.all(y[np.setdiff1d(np.arange(n), inner)] == 0)
    x1, y1 = f.solve_both(B[:, 0])
    assert x1.shape == (n,) and np.allclose(x1, x[:, 0]) and np.allclose(y1, y[:, 0])
    np.testing.assert_allclose(f.solve_mean(B), 0.5 * (x + y), atol=1e-12)
    assert f.solve_mean(B[:, 1]).shape == (n,)
    with pytest.raises(gd.InputError, match="rows"):
        f.solve_both(B[:-1])
    if backend not in ("superlu", "pardiso"):  # LU backends factorise indefinite matrices too
        with pytest.raises(gd.SolverError):
            gd.linalg.factorize_nested(sp.diags([1.0, -1.0, 2.0, 3.0]).tocsc(), np.array([0, 1, 2]), backend)


@pytest.mark.parametrize("backend", gd.linalg.available_backends())
@pytest.mark.parametrize("dominant", [True, False])
def test_own_solves_change_no_answer(backend, dominant):
    """use_own_solves (CVXOPT: the factor taken out for our supernodal sweeps, which skip the
    rows a sparse right-hand side leaves zero) gives the same solutions, sparse or dense."""
    n = 600
    A = _spd(n, dominant)
    rng = np.random.default_rng(2)
    inner = np.sort(rng.permutation(n)[:590])
    f, g = gd.linalg.factorize(A, backend), gd.linalg.factorize_nested(A, inner, backend)
    point, dense = np.zeros(n), rng.normal(size=n)
    point[17] = 1.0
    def solves():
        return [f.solve(point), f.solve(dense), g.solve_mean(point), *g.solve_both(dense)]
    before = solves()
    f.use_own_solves()
    g.use_own_solves()
    for x, y in zip(before, solves()):
        np.testing.assert_allclose(y, x, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(A @ f.solve(point), point, atol=1e-9)


@pytest.mark.parametrize("boundary", ["average", "neumann"])
def test_heat_solves_on_own_factors_equal_cvxopts(boundary, monkeypatch):
    """A reused solver on a large mesh solves single heat queries on our own factor from the
    second on: the same distances."""
    from geodesia.distance import heat

    m = gd.examples.plane_with_hole()
    monkeypatch.setattr(heat, "_OWN_HEAT_SOLVES_FROM", 10**9)
    ref = gd.HeatSolver(m, boundary=boundary)
    monkeypatch.setattr(heat, "_OWN_HEAT_SOLVES_FROM", 0)
    own = gd.HeatSolver(m, boundary=boundary)
    for src in (0, [3, 40], gd.SurfacePoint(5, [0.2, 0.3, 0.5])):
        np.testing.assert_allclose(own.distance(src), ref.distance(src), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("boundary", ["average", "dirichlet", "neumann"])
def test_underflow_far_from_the_source_is_reported(boundary):
    """A long strip and a tiny t: the heat underflows to 0 beyond ~150 edges; every boundary
    option notices (the average checks its own mean: 0 ≤ Dirichlet ≤ Neumann heat)."""
    m = gd.examples.plane_grid(400, 3)
    v = m.vertices.copy()
    v[:, 1] *= (1 / 399) / 0.5  # square cells
    strip = gd.TriangleMesh(v, m.faces)
    with pytest.warns(gd.GeodesiaWarning, match="underflowed"):
        gd.HeatSolver(strip, t_coef=0.1, boundary=boundary).distance(0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", gd.GeodesiaWarning)
        gd.HeatSolver(strip, boundary=boundary).distance(0)  # the default t does not underflow


@pytest.mark.parametrize("backend", gd.linalg.available_backends())
def test_factorize_many_shares_orderings_only_between_equal_patterns(backend):
    import scipy.sparse as sp

    A, B = _spd(300, True), _spd(300, False)  # different patterns; A and 2A + I share one
    mats = [A, B, (2 * A + sp.eye(300)).tocsc()]
    b = np.random.default_rng(2).normal(size=300)
    for m, f in zip(mats, gd.linalg.factorize_many(mats, backend)):
        np.testing.assert_allclose(m @ f.solve(b), b, atol=1e-9)


@pytest.mark.parametrize("boundary", ["average", "neumann"])
def test_vertex_batch_equals_the_general_path(boundary):
    """One vertex per query takes a vectorised path: the same numbers as one-element source lists,
    across components, with an unreferenced vertex and repeated sources."""
    comp = two_components()
    V = np.vstack([comp.vertices, [[9.0, 9.0, 9.0]]])  # vertex 8: referenced by no face
    m = gd.TriangleMesh(V, comp.faces)
    s = gd.HeatSolver(m, boundary=boundary)
    queries = [0, 5, 8, 0, 3]
    fast = s.distance_batch(queries)
    general = s.distance_batch([[q] for q in queries])
    np.testing.assert_array_equal(np.isinf(fast), np.isinf(general))
    np.testing.assert_allclose(fast[np.isfinite(fast)], general[np.isfinite(general)], rtol=0, atol=1e-12)
    assert fast[2, 8] == 0 and np.all(np.isinf(np.delete(fast[2], 8)))
    with pytest.raises(gd.InputError):
        s.distance_batch([0, m.n_vertices])


def test_agrees_with_potpourri3d():
    pp3d = pytest.importorskip("potpourri3d")
    m = gd.examples.icosphere(4)
    ours = gd.HeatSolver(m, boundary="neumann").distance(0)
    theirs = pp3d.MeshHeatMethodDistanceSolver(np.asarray(m.vertices), np.asarray(m.faces)).compute_distance(0)
    truth = m.analytic_distance(0)
    assert rel_errors(ours, truth)[0] <= rel_errors(theirs, truth)[0] * 1.1
    assert np.abs(ours - theirs).max() < 0.02 * truth.max()


def test_largest_shared_mesh_has_no_nan_and_inf_off_the_source_hemisphere():
    m = gd.load(shared_mesh_path("macaque_147k.ply"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", gd.GeodesiaWarning)  # no underflow at this size
        d = gd.HeatSolver(m).distance(0)
    assert not np.isnan(d).any()
    first = np.asarray(m.vertex_components) == m.vertex_components[0]
    assert np.all(np.isfinite(d[first])) and np.all(np.isinf(d[~first]))
    assert 60 < d[first].max() < 90  # exact max distance is 74.3 (PEERS.md)


@pytest.mark.parametrize("backend", gd.linalg.available_backends())
def test_every_backend_solves_batches_and_refuses_indefinite_matrices(backend):
    import scipy.sparse as sp

    A = sp.diags([4.0, 5.0, 6.0]) + sp.diags([1.0, 1.0], 1) + sp.diags([1.0, 1.0], -1)
    f = gd.linalg.factorize(A.tocsc(), backend)
    B = np.arange(6.0).reshape(3, 2)
    np.testing.assert_allclose(A @ f.solve(B), B, atol=1e-12)
    np.testing.assert_allclose(A @ f.solve(B[:, 0]), B[:, 0], atol=1e-12)
    if backend in ("superlu", "pardiso"):
        return  # LU backends factorise indefinite matrices too
    with pytest.raises(gd.SolverError):
        gd.linalg.factorize(sp.diags([1.0, -1.0, 2.0]).tocsc(), backend)
