"""Fast Marching: the triangle update, obtuse unfolding, convergence on developable meshes, options."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd
from geodesia import _core
from conftest import fin, largest_component_source, load_shared, two_components
from geodesia.distance._front import as_target_vertices


def mean_rel(d, truth):
    return np.abs(d - truth).mean() / truth.max()


def test_triangle_update_reproduces_planar_fronts():
    """A plane wave through A and B reaches C exactly when it comes from outside the triangle."""
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(2000):
        pa, pb, pc = rng.normal(size=(3, 2))
        n = rng.normal(size=2)
        n /= np.linalg.norm(n)
        da, db, dc = pa @ n, pb @ n, pc @ n
        shift = -min(da, db)
        da, db, dc = da + shift, db + shift, dc + shift
        b, a = np.linalg.norm(pa - pc), np.linalg.norm(pb - pc)
        cos_c = (pa - pc) @ (pb - pc) / (a * b)
        # The front comes from outside iff -n (the direction back to the front) is inside angle C.
        m = np.linalg.solve(np.stack([pa - pc, pb - pc], 1), -n)
        t = _core.fmm_triangle_update(da, db, a, b, cos_c)
        if np.all(m > 1e-6) and dc >= max(da, db) + 1e-9:
            assert t == pytest.approx(dc, rel=1e-9, abs=1e-9)
            checked += 1
        else:
            assert t <= min(da + b, db + a) + 1e-12  # never worse than the edge updates
    assert checked > 100


def test_circular_update_reproduces_point_sources():
    """Novotni & Klein: with d_A, d_B the distances from a point source S beyond AB, C gets |CS|
    exactly when S–C crosses AB (and |CS| ≥ both); otherwise the planar update."""
    rng = np.random.default_rng(1)
    exact = fallback = 0
    for _ in range(2000):
        pa, pb, pc, ps = rng.normal(size=(4, 2))
        e = pb - pa
        side = lambda p: e[0] * (p[1] - pa[1]) - e[1] * (p[0] - pa[0])  # noqa: E731
        if side(ps) * side(pc) >= 0:
            continue  # the source must lie beyond AB
        da, db, dc = np.linalg.norm(pa - ps), np.linalg.norm(pb - ps), np.linalg.norm(pc - ps)
        b, a = np.linalg.norm(pa - pc), np.linalg.norm(pb - pc)
        cos_c = (pa - pc) @ (pb - pc) / (a * b)
        t = _core.fmm_circular_update(da, db, a, b, cos_c)
        x = ps + (pc - ps) * side(ps) / (side(ps) - side(pc))  # S–C meets the line AB here
        w = (x - pa) @ (pb - pa) / ((pb - pa) @ (pb - pa))
        if 1e-6 < w < 1 - 1e-6 and dc >= max(da, db) + 1e-9:
            assert t == pytest.approx(min(dc, da + b, db + a), rel=1e-9)
            exact += 1
        elif not (-1e-6 < w < 1 + 1e-6):
            assert t == _core.fmm_triangle_update(da, db, a, b, cos_c)
            fallback += 1
    assert exact > 100 and fallback > 100


def test_circular_fronts_are_exact_on_planes_and_converge_on_spheres():
    m = gd.examples.plane_grid(33, 33, jitter=0.3, seed=2)
    src = 33 * 16 + 16
    truth = np.linalg.norm(m.vertices - m.vertices[src], axis=1)
    planar = mean_rel(gd.FastMarchingSolver(m).distance(src), truth)
    circular = mean_rel(gd.distance(m, src, method="fast_marching", update="circular"), truth)
    assert circular < 1e-5 and circular < 0.01 * planar  # 7e-8 vs 9e-3
    # A face point: its corners start exact, and the circle around it carries on.
    p = gd.SurfacePoint(100, (0.2, 0.3, 0.5))
    truth = np.linalg.norm(m.vertices - p.position(m), axis=1)
    assert mean_rel(gd.FastMarchingSolver(m, update="circular").distance(p), truth) < 1e-4
    errors = []
    for level in (3, 4, 5):
        s = gd.examples.icosphere(level)
        v = s.vertices / np.linalg.norm(s.vertices, axis=1, keepdims=True)
        truth = np.arccos(np.clip(v @ v[0], -1, 1))
        errors.append([mean_rel(gd.FastMarchingSolver(s, update=u).distance(0), truth) for u in ("planar", "circular")])
    errors = np.array(errors)
    assert np.all(np.diff(errors[:, 1]) < 0) and np.all(errors[1:, 1] < errors[1:, 0])  # 9e-4 vs 3.6e-3 at level 5
    with pytest.raises(gd.InputError, match="update"):
        gd.FastMarchingSolver(m, update="spherical")


def test_circular_fronts_with_several_sources_and_astar():
    """Two sources on a plane: nearly the Euclidean min (mixed-label faces take edge updates near
    the bisector), labels the nearest source off it; A* with landmarks close to the sweep."""
    m = gd.examples.plane_grid(33, 33, jitter=0.3, seed=2)
    sources = [33 * 8 + 8, 33 * 24 + 20]
    e = np.linalg.norm(m.vertices[:, None] - m.vertices[sources][None], axis=2)
    solver = gd.FastMarchingSolver(m, update="circular")
    r = solver.propagate(sources)
    assert mean_rel(r.distance, e.min(axis=1)) < 1e-4  # 2.7e-5
    off = np.abs(e[:, 0] - e[:, 1]) > 0.05
    assert np.array_equal(r.nearest_source[off], e.argmin(axis=1)[off])
    far = m.n_vertices - 1
    d = solver.distance_between(sources[0], far, heuristic=gd.LandmarkIndex(m, 8, method="fast_marching"))
    assert d == pytest.approx(solver.distance(sources[0])[far], rel=2e-3)


def test_triangle_update_edge_fallback():
    # Degenerate corner: only edge updates.
    assert _core.fmm_triangle_update(0.0, 1.0, 1.0, 1.0, 1.0) == 1.0
    assert _core.fmm_triangle_update(np.inf, 0.5, 2.0, 1.0, 0.0) == 2.5


@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_plane_converges(jitter):
    errors, hs = [], []
    for n in (9, 17, 33, 65):
        m = gd.examples.plane_grid(n, n, jitter=jitter, seed=1)
        s = (n // 2) * n + n // 2
        d = gd.distance(m, s, method="fast_marching")
        errors.append(mean_rel(d, m.analytic_distance(s)))
        hs.append(m.mean_edge_length)
        assert np.all(d >= m.analytic_distance(s) - 1e-12)  # an upper bound on flat meshes
    order = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert order > 0.4 and errors[-1] < 0.01  # observed: about 0.7 (regular), 0.5 (jittered)


def test_grid_diagonal_and_axes_are_exact():
    m = gd.examples.plane_grid(17, 17)
    d = gd.distance(m, 0, method="fast_marching")
    truth = m.analytic_distance(0)
    axes = np.r_[0:17, 0:17 * 17:17]
    diag = np.arange(17) * 18
    np.testing.assert_allclose(d[axes], truth[axes], atol=1e-12)
    np.testing.assert_allclose(d[diag], truth[diag], atol=1e-12)


@pytest.mark.parametrize("make", [lambda: gd.examples.cylinder(48, 17), lambda: gd.examples.cone(48, 16)])
def test_developable_meshes(make):
    m = make()
    s = m.n_vertices // 2
    assert mean_rel(gd.FastMarchingSolver(m).distance(s), m.analytic_distance(s)) < 0.015


def test_obtuse_unfolding_beats_plain_update():
    m = gd.examples.obtuse_plane(41, 60, dy=0.08)
    assert np.degrees(m.corner_angles.max()) > 160
    s = 30 * 41 + 20
    truth = m.analytic_distance(s)
    unfolded = gd.FastMarchingSolver(m)
    plain = gd.FastMarchingSolver(m, unfold_obtuse=False)
    assert unfolded.n_unfolded > 0.95 * unfolded.n_obtuse
    e_unfolded = mean_rel(unfolded.distance(s), truth)
    e_plain = mean_rel(plain.distance(s), truth)
    e_graph = mean_rel(gd.distance(m, s), truth)
    assert e_unfolded < 0.003 and e_unfolded < e_plain / 10 and e_plain < e_graph


def test_sphere_converges():
    errs = [mean_rel(gd.FastMarchingSolver(m).distance(0), m.analytic_distance(0))
            for m in (gd.examples.icosphere(k) for k in (2, 3, 4))]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.01


def test_multi_source_is_close_to_min_and_labels_are_nearest():
    m = gd.examples.plane_grid(33, 33)
    solver = gd.FastMarchingSolver(m)
    sources = [0, 1088, 560]
    single = np.array([solver.distance(s) for s in sources])
    r = solver.propagate(sources)
    # Faces between two sources use edge updates, so the multi-source front is a little longer there.
    assert np.abs(r.distance - single.min(axis=0)).max() < 0.03 * r.distance.max()
    assert np.abs(r.distance - single.min(axis=0)).mean() < 0.002 * r.distance.max()
    truth = np.array([m.analytic_distance(s) for s in sources])
    agree = r.nearest_source == truth.argmin(axis=0)
    assert agree.mean() > 0.97


def test_face_point_source_first_ring_exact():
    m = gd.examples.plane_grid(9, 9)
    p = gd.SurfacePoint(20, [0.2, 0.5, 0.3])
    d = gd.FastMarchingSolver(m).distance(p)
    truth = m.analytic_distance(p)
    np.testing.assert_allclose(d[m.faces[20]], truth[m.faces[20]], rtol=1e-12)
    assert mean_rel(d, truth) < 0.05


def test_targets_and_max_distance():
    m = gd.examples.plane_grid(40, 40)
    solver = gd.FastMarchingSolver(m)
    full = solver.distance(0)
    near = solver.distance(0, targets=[41])
    assert near[41] == full[41] and solver.last_visited < m.n_vertices // 10
    capped = solver.distance(0, max_distance=0.3)
    inside = full <= 0.3
    np.testing.assert_array_equal(capped[inside], full[inside])
    assert np.all(np.isinf(capped[~inside]))


def test_one_label_is_filled_in_where_reached():
    """With one source (or several sharing a label) the front tracks no labels and fills them in
    at the end: the source's label wherever a distance is final, -1 elsewhere."""
    m = gd.examples.plane_grid(40, 40)
    solver = gd.FastMarchingSolver(m)
    for kwargs in ({}, {"max_distance": 0.3}, {"targets": [41]}):
        r = solver.propagate(0, **kwargs)
        reached = np.isfinite(r.distance)
        assert reached.sum() >= 3 and np.all(r.nearest_source[reached] == 0)
        assert np.all(r.nearest_source[~reached] == -1) and (kwargs == {}) == reached.all()
    d = gd.FastMarchingSolver(two_components()).propagate(0)
    assert np.array_equal(d.nearest_source == 0, np.isfinite(d.distance))


def test_robust_on_non_manifold_disconnected_and_unreferenced():
    d = gd.FastMarchingSolver(fin()).distance(2)
    assert np.all(np.isfinite(d))
    d = gd.FastMarchingSolver(two_components()).distance(0)
    assert np.all(np.isinf(d[4:])) and np.all(np.isfinite(d[:4]))
    lonely = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 3, 3]], [[0, 1, 2]])
    assert gd.FastMarchingSolver(lonely).distance(3).tolist() == [np.inf, np.inf, np.inf, 0.0]


def test_options_are_validated():
    m = gd.examples.plane_grid(4, 4)
    with pytest.raises(gd.InputError, match="max_unfold_steps"):
        gd.FastMarchingSolver(m, max_unfold_steps=-1)
    with pytest.raises(gd.InputError, match="out of range"):
        gd.FastMarchingSolver(m).distance(99)
    with pytest.raises(gd.InputError, match="must be a TriangleMesh"):
        gd.FastMarchingSolver(None)
    with pytest.raises(ValueError, match="out of range"):
        gd.FastMarchingSolver(m)._fm.run(np.array([99], np.int32), np.zeros(1), np.zeros(1, np.int32), np.inf,
                                         np.zeros(0, np.int32), 0, np.zeros((0, 3)), np.zeros(0), 0.0)


def test_better_than_potpourri3d_fmm():
    pp3d = pytest.importorskip("potpourri3d")
    m = gd.examples.plane_grid(33, 33, jitter=0.4, seed=4)
    s = 16 * 33 + 16
    truth = m.analytic_distance(s)
    ours = gd.FastMarchingSolver(m).distance(s)
    theirs = np.asarray(pp3d.MeshFastMarchingDistanceSolver(np.asarray(m.vertices), np.asarray(m.faces))
                        .compute_distance([[(s, [])]])).ravel()
    assert mean_rel(ours, truth) < mean_rel(theirs, truth)


# ---------------------------------------------------------------------- back-traced paths
@pytest.mark.parametrize("method", ["fast_marching", "heat"])
def test_backtraced_path_on_plane(method):
    m = gd.examples.plane_grid(33, 33, jitter=0.3, seed=2)
    s, t = 0, 33 * 33 - 1
    path = gd.geodesic_path(m, s, t, method=method)
    straight = np.linalg.norm(m.vertices[t] - m.vertices[s])
    assert straight <= path.length < straight * 1.01
    assert np.allclose(path.points[0], m.vertices[s]) and np.allclose(path.points[-1], m.vertices[t])
    assert np.allclose(path.surface_points.positions(m), path.points)
    assert np.all(np.abs(path.points[:, 2]) < 1e-12)


def test_backtrace_of_exact_field_is_nearly_straight_and_monotone():
    m = gd.examples.plane_grid(21, 21, jitter=0.3, seed=5)
    target = gd.SurfacePoint(300, [0.3, 0.3, 0.4])
    d = m.analytic_distance(10)
    path = gd.backtrace_path(m, d, target, 10)
    straight = np.linalg.norm(target.position(m) - m.vertices[10])
    assert straight <= path.length < straight * 1.01  # the P1 interpolant of a cone is not a cone
    values = [float(b @ d[m.faces[f]]) for f, b in zip(path.surface_points.faces, path.surface_points.barycentric)]
    assert np.all(np.diff(values) >= -1e-12)  # from the source up to the target


def test_backtrace_goes_around_a_hole():
    m = gd.examples.plane_with_hole(26)
    xy = m.vertices[:, :2]
    s = int(np.argmin(np.linalg.norm(xy - [0.5, 0.0], axis=1)))
    t = int(np.argmin(np.linalg.norm(xy - [0.5, 1.0], axis=1)))
    path = gd.geodesic_path(m, s, t, method="fast_marching")
    exact = m.analytic_distance(s)[t]
    assert exact <= path.length + 1e-9 and path.length < exact * 1.02


def test_backtrace_to_face_point_source_and_errors():
    m = gd.examples.plane_grid(9, 9)
    src = gd.SurfacePoint(5, [0.2, 0.3, 0.5])
    d = gd.FastMarchingSolver(m).distance(src)
    path = gd.backtrace_path(m, d, 80, src)
    assert np.allclose(path.points[0], src.position(m))
    with pytest.raises(gd.InputError, match="shape"):
        gd.backtrace_path(m, d[:-1], 80, src)
    with pytest.raises(gd.InputError, match="not reached"):
        gd.backtrace_path(m, np.full(m.n_vertices, np.inf), 80, 0)
    with pytest.raises(gd.SolverError, match="local minimum"):
        gd.backtrace_path(m, np.zeros(m.n_vertices), 80, 0)  # a flat field leads nowhere


# ---------------------------------------------------------------------- heuristic (A*) queries
def test_graph_astar_is_exact_and_visits_less():
    m = gd.examples.plane_grid(50, 50, jitter=0.3, seed=7)
    solver = gd.GraphSolver(m)
    s, t = 0, 50 * 30 + 20
    full = solver.distance(s)[t]
    index = gd.LandmarkIndex(m, 8)
    visited = {}
    for h in (None, "euclidean", index):
        assert solver.distance_between(s, t, heuristic=h) == full
        visited[type(h).__name__] = solver.last_visited
    assert visited["LandmarkIndex"] < visited["str"] < visited["NoneType"]
    # A face-point target: the corner bound with slack keeps it exact.
    p = gd.SurfacePoint(1000, [0.2, 0.3, 0.5])
    expect = solver.distance_between(s, p)
    assert solver.distance_between(s, p, heuristic=index) == pytest.approx(expect, rel=1e-15)
    assert solver.distance_between(s, p, heuristic="euclidean") == pytest.approx(expect, rel=1e-15)


def test_landmark_bound_is_a_lower_bound():
    m = gd.examples.icosphere(3)
    index = gd.LandmarkIndex(m, 6)
    d = gd.GraphSolver(m).distance(5)
    for v in range(0, m.n_vertices, 37):
        assert index.lower_bound(5, v) <= d[v] + 1e-12
    assert len(index) == 6 and index.fields.shape == (6, m.n_vertices)


def test_fast_marching_heuristic_query_keeps_the_full_sweeps_value():
    """A heuristic prunes the front but keeps its order: the far corner's value is the full
    sweep's; A* (``astar=True``) visits fewer vertices at a value within 1e-3 of it."""
    m = gd.examples.plane_grid(80, 80, jitter=0.2, seed=3)
    solver = gd.FastMarchingSolver(m)
    s, t = 0, 80 * 80 - 1
    full = solver.distance(s)[t]
    index = gd.LandmarkIndex(m, 8, method="fast_marching")
    # 6,400 vertices: a small mesh, where the plain front answers (the same value, no A* front).
    assert solver.distance_between(s, t, heuristic=index) == full and solver.last_astar_visited == 0
    with pytest.raises(gd.InputError, match="another mesh"):  # the heuristic is still checked
        solver.distance_between(s, t, heuristic=gd.LandmarkIndex(gd.examples.plane_grid(5, 5), 2))
    import importlib

    module = importlib.import_module("geodesia.distance.fast_marching")
    small, module.PRUNE_FROM_VERTICES = module.PRUNE_FROM_VERTICES, 0
    try:
        check_pruned_queries(solver, m, s, t, full, index, module)
    finally:
        module.PRUNE_FROM_VERTICES = small


def check_pruned_queries(solver, m, s, t, full, index, module):
    for h in (index, "euclidean"):
        assert solver.distance_between(s, t, heuristic=h) == pytest.approx(full, rel=1e-12)
        pruned = solver.last_visited
        assert pruned < m.n_vertices and solver.last_astar_visited > 0
        d = solver.distance_between(s, t, heuristic=h, astar=True)
        # Supports still on the front lend their tentative values: 5e-4 here (1.3e-3 when only
        # accepted ones counted, the A* front then taking edge updates where its side is unvisited).
        assert d == pytest.approx(full, rel=1e-3) and d >= full
        assert solver.last_visited < pruned
    solver.distance_between(s, t, heuristic=index, astar=True)
    assert solver.last_visited < 0.2 * m.n_vertices  # a far point-to-point query within 20 % of the vertices
    # Pruned too much (a margin far below zero: not seen with the default), it falls back to the
    # plain front rather than answer from a cut-off one.
    margin, module.PRUNE_MARGIN = module.PRUNE_MARGIN, -1e6
    try:
        assert solver.distance_between(s, t, heuristic=index) == full and solver.last_visited == m.n_vertices
    finally:
        module.PRUNE_MARGIN = margin
    # A face-point target: its corners are the targets (the A* front bounds each).
    p = gd.SurfacePoint(5000, [0.2, 0.3, 0.5])
    assert solver.distance_between(s, p, heuristic=index) == pytest.approx(solver.distance_between(s, p), rel=1e-12)


@pytest.mark.parametrize("name", ["spot.obj", "fandisk.obj", "ogre.obj"])
def test_fast_marching_heuristic_queries_on_real_meshes_match_the_full_sweep(name, monkeypatch):
    """Random pairs on real meshes (scans, CAD, many components): the pruned front's value is the
    full sweep's to 1e-9 relative, with the Euclidean bound and with landmarks (pruned on the
    small meshes too)."""
    import importlib

    monkeypatch.setattr(importlib.import_module("geodesia.distance.fast_marching"), "PRUNE_FROM_VERTICES", 0)
    m = load_shared(name)
    solver = gd.FastMarchingSolver(m)
    s = largest_component_source(m)
    full = solver.distance(s)
    reach = np.flatnonzero(np.isfinite(full))
    targets = np.random.default_rng(5).choice(reach, 6, replace=False)
    index = gd.LandmarkIndex(m, 16, method="fast_marching")
    for h in ("euclidean", index):
        for t in targets:
            assert solver.distance_between(s, int(t), heuristic=h) == pytest.approx(full[t], rel=1e-9)


def test_heuristic_arguments_are_checked():
    m = gd.examples.plane_grid(5, 5)
    other = gd.LandmarkIndex(gd.examples.plane_grid(5, 5), 2)
    with pytest.raises(gd.InputError, match="another mesh"):
        gd.GraphSolver(m).distance_between(0, 24, heuristic=other)
    with pytest.raises(gd.InputError, match="heuristic must be"):
        gd.GraphSolver(m).distance_between(0, 24, heuristic="manhattan")
    with pytest.raises(gd.InputError, match="n_landmarks"):
        gd.LandmarkIndex(m, 0)


# ---------------------------------------------------------------------- virtual source propagation
@pytest.mark.parametrize("make", [lambda: gd.examples.plane_grid(21, 21, jitter=0.3), lambda: gd.examples.cylinder(32, 9),
                                  lambda: gd.examples.cone(32, 8), lambda: gd.examples.plane_with_hole(26),
                                  lambda: gd.examples.obtuse_plane()])
def test_virtual_source_is_near_exact_on_developable_meshes(make):
    m = make()
    s = 5
    truth = m.analytic_distance(s)
    d = gd.distance(m, s, method="virtual_source")
    graph = gd.distance(m, s, method="graph")
    assert mean_rel(d, truth) < 0.006 and mean_rel(d, truth) < mean_rel(graph, truth) / 5
    assert np.all(d >= truth - 1e-9)  # bends only lengthen: an upper bound on flat meshes


def test_virtual_source_multi_source_face_points_and_max_distance():
    m = gd.examples.plane_grid(25, 25)
    solver = gd.VirtualSourceSolver(m)
    p = gd.SurfacePoint(100, [0.2, 0.3, 0.5])
    r = solver.propagate([0, p])
    truth = np.minimum(m.analytic_distance(0), m.analytic_distance(p))
    assert mean_rel(r.distance, truth) < 0.002
    assert (r.nearest_source == np.argmin([m.analytic_distance(0), m.analytic_distance(p)], axis=0)).mean() > 0.98
    capped = solver.distance(0, max_distance=0.4)
    full = solver.distance(0)
    np.testing.assert_array_equal(capped[full <= 0.4], full[full <= 0.4])
    assert np.all(np.isinf(capped[full > 0.4]))
    assert solver.last_expansions >= m.n_faces // 10
    # Jittered (faces improved after their expansion): a stopped front's corners come from the
    # faces it reached, a full sweep's from each expansion; the same values within the cap.
    jittered = gd.VirtualSourceSolver(gd.examples.plane_grid(25, 25, jitter=0.4, seed=3))
    full = jittered.distance(300)
    capped = jittered.distance(300, max_distance=0.3)
    np.testing.assert_array_equal(capped[full <= 0.3], full[full <= 0.3])


@pytest.mark.parametrize("make", [lambda: gd.examples.plane_grid(40, 40, jitter=0.3, seed=4),
                                  lambda: gd.examples.icosphere(4), lambda: gd.examples.torus(48, 16)])
def test_virtual_source_targets_stop_early_with_the_full_sweeps_values(make):
    """`targets`: the front stops once its faces lie beyond every target's distance by the
    longest edge (a face's corners are within that of its centroid, the front's key), so the
    targets come out exactly as in a full sweep, near ones for a fraction of its expansions."""
    m = make()
    solver = gd.VirtualSourceSolver(m)
    full = solver.distance(0)
    n_full = solver.last_expansions
    rng = np.random.default_rng(1)
    order = np.argsort(full)
    near = [int(order[len(order) // 20])]
    for targets in (near, [int(t) for t in rng.choice(m.n_vertices, 5, replace=False)],
                    gd.SurfacePoint(int(m.vertex_faces(near[0])[0]), [0.2, 0.3, 0.5])):
        d = solver.distance(0, targets=targets)
        t = as_target_vertices(m, targets, "test")
        np.testing.assert_array_equal(d[t], full[t])  # the others: as far as the front got, or inf
    solver.distance(0, targets=near)
    assert solver.last_expansions < 0.3 * n_full
    r = solver.propagate([0, 5], targets=near)
    np.testing.assert_array_equal(r.distance[near], solver.propagate([0, 5]).distance[near])
    assert gd.distance(m, 0, method="virtual_source", targets=near)[near[0]] == full[near[0]]
    with pytest.raises(gd.InputError, match="targets"):
        solver.distance(0, targets=[m.n_vertices])


def test_virtual_source_queries_do_not_leak_into_each_other():
    """The solver keeps its queue between queries (and a concurrent query makes its own): an
    early stop leaving entries behind, another source, labels, then the first query again —
    each equal to a fresh solver's answer."""
    import concurrent.futures

    m = gd.examples.plane_grid(30, 30, jitter=0.3, seed=2)
    solver = gd.VirtualSourceSolver(m)
    first = solver.distance(7)
    solver.distance(400, max_distance=0.2)
    solver.propagate([3, 600])
    np.testing.assert_array_equal(solver.distance(7), first)
    np.testing.assert_array_equal(gd.VirtualSourceSolver(m).distance(600), solver.distance(600))
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(solver.distance, [7, 600] * 4))
    for d, s in zip(results, [7, 600] * 4):
        np.testing.assert_array_equal(d, first if s == 7 else solver.distance(600))


def test_virtual_source_robustness():
    d = gd.VirtualSourceSolver(fin()).distance(2)
    assert np.all(np.isfinite(d)) and d[2] == 0
    d = gd.VirtualSourceSolver(two_components()).distance(0)
    assert np.all(np.isinf(d[4:])) and np.all(np.isfinite(d[:4]))
    lonely = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 3, 3]], [[0, 1, 2]])
    assert gd.VirtualSourceSolver(lonely).distance(3).tolist() == [np.inf, np.inf, np.inf, 0.0]
    no_vertex, no_face = (np.zeros(0, np.int32),) * 2, (np.zeros(0, np.int32), np.zeros((0, 3)), np.zeros(0, np.int32))
    vm = gd.VirtualSourceSolver(lonely)._vm
    no_targets = np.zeros(0, np.int32)
    with pytest.raises(ValueError, match="seed face 7 is out of range"):
        vm.run(*no_vertex, np.array([7], np.int32), np.zeros((1, 3)), np.zeros(1, np.int32), np.inf, no_targets)
    with pytest.raises(ValueError, match="source vertex 9 is out of range"):
        vm.run(np.array([9], np.int32), np.zeros(1, np.int32), *no_face, np.inf, no_targets)
    with pytest.raises(ValueError, match="disagree"):
        vm.run(np.array([0], np.int32), np.zeros(2, np.int32), *no_face, np.inf, no_targets)


def bowtie_squares(n: int = 6) -> gd.TriangleMesh:
    """Two flat n×n grids in the plane touching at one corner only (a bow-tie vertex): every
    path from one square to the other runs through that corner."""
    a = gd.examples.plane_grid(n, n)
    corner = int(np.argmax(a.vertices[:, 0] + a.vertices[:, 1]))  # the (1, 1) corner
    b_vertices = 2 * a.vertices[corner] - a.vertices  # point reflection through the corner
    keep = np.arange(a.n_vertices) != corner
    remap = np.empty(a.n_vertices, np.int64)
    remap[keep] = a.n_vertices + np.arange(a.n_vertices - 1)
    remap[corner] = corner
    return gd.TriangleMesh(np.vstack([a.vertices, b_vertices[keep]]), np.vstack([a.faces, remap[a.faces][:, ::-1]]))


@pytest.mark.parametrize("method", ["virtual_source", "fast_marching", "exact"])
def test_paths_run_through_a_bowtie_vertex(method):
    """A bow-tie vertex joins two fans: the far square is reached through it (virtual sources
    once left it at inf), at the analytic distance d(s, corner) + |corner − v| on flat squares."""
    m = bowtie_squares()
    assert len(m.nonmanifold_vertices) == 1
    corner = int(m.nonmanifold_vertices[0])
    s = 0
    truth = np.linalg.norm(m.vertices - m.vertices[s], axis=1)
    far = np.arange(m.n_vertices) >= (m.n_vertices + 1) // 2  # the reflected square
    truth[far] = np.linalg.norm(m.vertices[corner] - m.vertices[s]) + np.linalg.norm(m.vertices[far] - m.vertices[corner], axis=1)
    d = gd.distance(m, s, method=method)
    assert np.all(np.isfinite(d))
    if method == "exact":
        np.testing.assert_allclose(d, truth, atol=1e-12)
    elif method == "virtual_source":  # bends only lengthen paths on flat meshes
        assert np.all(d >= truth - 1e-12) and mean_rel(d, truth) < 0.002 and np.max(d - truth) < 0.005 * truth.max()
    else:
        assert np.max(np.abs(d - truth)) < 0.05 * truth.max()
    # and from the far square back (a face point there)
    p = gd.SurfacePoint(int(np.flatnonzero(np.all(far[m.faces], axis=1))[3]), [0.2, 0.3, 0.5])
    d2 = gd.distance(m, p, method=method)
    assert np.all(np.isfinite(d2))


def test_landmarks_sit_on_the_periphery_and_cut_a_far_query():
    m = gd.examples.plane_grid(60, 60, jitter=0.3, seed=1)
    index = gd.LandmarkIndex(m, 8)
    centre = m.vertices.mean(axis=0)
    radius = np.linalg.norm(m.vertices - centre, axis=1)
    assert radius[index.landmarks[0]] > 0.99 * radius.max()  # the first landmark is a corner, not a random vertex
    solver = gd.GraphSolver(m)
    far = m.n_vertices - 1
    full = solver.distance(0)[far]
    d = solver.distance_between(0, far, heuristic=index)
    assert d == full and solver.last_visited < 0.05 * m.n_vertices


@pytest.mark.parametrize("name", ["fertility.off", "ogre.obj", "macaque_147k.ply"])
def test_virtual_sources_on_real_meshes_are_within_the_published_error(name):
    """The issue's target, mean per-vertex relative error ≤ 0.3 % against exact distances
    (beyond 5 % of the largest distance, where relative errors mean something), on the shared
    meshes where it was hardest: the macaque (0.296 % with the bucket queue, 0.348 % with the
    sorted one it replaced), fertility and ogre (many components)."""
    m = load_shared(name)
    s = largest_component_source(m)
    exact = gd.ExactSolver(m).distance(s)
    d = gd.VirtualSourceSolver(m).distance(s)
    reached = np.isfinite(exact)
    np.testing.assert_array_equal(np.isfinite(d), reached)
    far = reached & (exact > 0.05 * exact[reached].max())
    rel = np.abs(d[far] - exact[far]) / exact[far]
    assert rel.mean() < 0.003
