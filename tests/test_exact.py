"""Exact polyhedral geodesics: analytic truth on developable meshes, invariants, peers."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd
from conftest import fin, shared_mesh_path, two_components


def saddle(k: int = 12, height: float = 0.8) -> gd.TriangleMesh:
    """Two rings around an apex with zig-zag heights: a saddle apex (angle sum > 2π) and a rim."""
    ang = np.linspace(0, 2 * np.pi, k + 1)[:-1]
    zig = (-1) ** np.arange(k)
    v = np.vstack([[0, 0, 0], np.stack([np.cos(ang), np.sin(ang), height * zig], 1),
                   np.stack([2 * np.cos(ang), 2 * np.sin(ang), 2 * height * zig], 1)])
    f = []
    for i in range(k):
        j = (i + 1) % k
        f += [[0, 1 + i, 1 + j], [1 + i, 1 + k + i, 1 + k + j], [1 + i, 1 + k + j, 1 + j]]
    return gd.TriangleMesh(v, f)


@pytest.mark.parametrize("make", [
    lambda: gd.examples.plane_grid(21, 21), lambda: gd.examples.plane_grid(20, 20, jitter=0.4, seed=2),
    lambda: gd.examples.obtuse_plane(21, 30), lambda: gd.examples.cylinder(32, 9), lambda: gd.examples.cone(32, 8),
    lambda: gd.examples.plane_with_hole(26)])
def test_exact_on_flat_and_developable_meshes(make):
    m = make()
    solver = gd.ExactSolver(m)
    for s in (0, m.n_vertices // 2, m.n_vertices - 1):  # corner, centre (the tie case), far corner
        d = solver.distance(s)
        truth = m.analytic_distance(s)
        np.testing.assert_allclose(d, truth, rtol=1e-12, atol=1e-12 * truth.max())


def test_face_point_source_is_exact_on_a_plane():
    m = gd.examples.plane_grid(15, 15, jitter=0.3, seed=4)
    p = gd.SurfacePoint(77, [0.2, 0.3, 0.5])
    d = gd.ExactSolver(m).distance(p)
    np.testing.assert_allclose(d, m.analytic_distance(p), rtol=1e-12, atol=1e-13)


def test_symmetry_triangle_inequality_and_bounds():
    m = gd.examples.torus(24, 12)
    solver = gd.ExactSolver(m)
    idx = [0, 37, 101, 200, 255]
    D = np.array([solver.distance(i) for i in idx])
    sub = D[:, idx]
    np.testing.assert_allclose(sub, sub.T, rtol=1e-10)
    for a in range(len(idx)):
        for b in range(len(idx)):
            assert np.all(sub[a, b] <= sub[a, :] + sub[:, b] + 1e-10)
    graph = gd.distance(m, 0)
    euclid = np.linalg.norm(m.vertices - m.vertices[0], axis=1)
    assert np.all(D[0] <= graph + 1e-12) and np.all(D[0] >= euclid - 1e-12)


def test_multi_source_is_min_and_labels_are_voronoi():
    m = gd.examples.icosphere(3)
    solver = gd.ExactSolver(m)
    sources = [0, 100, 400]
    singles = np.array([solver.distance(s) for s in sources])
    r = solver.propagate(sources)
    np.testing.assert_allclose(r.distance, singles.min(axis=0), rtol=1e-12)
    chosen = singles[r.nearest_source, np.arange(m.n_vertices)]
    np.testing.assert_allclose(chosen, r.distance, rtol=1e-12)


def test_saddle_vertex_paths_bend_through_it():
    m = saddle()
    assert m.vertex_types()[0] == gd.VertexType.HYPERBOLIC
    d = gd.ExactSolver(m).distance(1)
    pg = pytest.importorskip("pygeodesic.geodesic")
    ref, _ = pg.PyGeodesicAlgorithmExact(np.asarray(m.vertices), np.asarray(m.faces)).geodesicDistances(np.array([1]), None)
    np.testing.assert_allclose(d, ref, rtol=1e-12, atol=1e-13)


def test_scale_invariance_and_rigid_motion():
    m = gd.examples.icosphere(2)
    d = gd.ExactSolver(m).distance(3)
    for s in (1e-6, 1e6):
        scaled = gd.TriangleMesh(s * m.vertices, m.faces)
        np.testing.assert_allclose(gd.ExactSolver(scaled).distance(3), s * d, rtol=1e-10)


def test_max_distance_and_targets():
    m = gd.examples.plane_grid(41, 41, jitter=0.2, seed=9)
    solver = gd.ExactSolver(m)
    full = solver.distance(0)
    full_windows = solver.last_windows
    capped = solver.distance(0, max_distance=0.3)
    inside = full <= 0.3
    np.testing.assert_allclose(capped[inside], full[inside], rtol=1e-14)
    assert np.all(np.isinf(capped[~inside]))
    near = solver.distance(0, targets=[42])
    assert near[42] == pytest.approx(full[42], rel=1e-14)
    assert solver.last_windows < full_windows / 10  # a near pair costs a small part of a sweep


def test_unreachable_unreferenced_and_refusals():
    d = gd.ExactSolver(two_components()).distance(0)
    assert np.all(np.isinf(d[4:])) and np.all(np.isfinite(d[:4]))
    lonely = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 3, 3]], [[0, 1, 2]])
    assert gd.ExactSolver(lonely).distance(3).tolist() == [np.inf, np.inf, np.inf, 0.0]
    with pytest.raises(gd.MeshError, match="manifold"):
        gd.ExactSolver(fin())
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    with pytest.raises(gd.InputError, match="oriented"):
        gd.ExactSolver(gd.TriangleMesh(v, [[0, 1, 2], [1, 2, 3]]))
    with pytest.warns(gd.GeodesiaWarning):
        flat = gd.TriangleMesh(v + [[2, 0, 0]], [[0, 1, 2], [1, 3, 2], [0, 4, 1]])
    d = gd.ExactSolver(flat).distance(2)  # a slit face (vertex 1 lies between 0 and 4): crossed
    assert np.all(np.isfinite(d)) and d[4] == pytest.approx(1 + np.sqrt(2))  # 4 hangs on a sliver off vertex 1


def test_window_cap_raises_instead_of_hanging():
    m = gd.examples.icosphere(3)
    with pytest.raises(gd.SolverError, match="window limit"):
        gd.ExactSolver(m, max_windows=10).distance(0)


def test_matches_pygeodesic_on_real_mesh():
    pg = pytest.importorskip("pygeodesic.geodesic")
    m = gd.load(shared_mesh_path("spot.obj"))
    v, f = np.asarray(m.vertices), np.asarray(m.faces)
    algo = pg.PyGeodesicAlgorithmExact(v, f)
    solver = gd.ExactSolver(m)
    for s in (0, 1000, 2500):
        ref, _ = algo.geodesicDistances(np.array([s]), None)
        np.testing.assert_allclose(solver.distance(s), ref, rtol=1e-9, atol=1e-12)


def test_matches_gdist():
    gdist = pytest.importorskip("gdist")
    m = gd.examples.torus(20, 10)
    ref = gdist.compute_gdist(np.asarray(m.vertices, np.float64), np.asarray(m.faces, np.int32),
                              source_indices=np.array([0], np.int32))
    np.testing.assert_allclose(gd.ExactSolver(m).distance(0), ref, rtol=1e-9, atol=1e-12)


def test_truck_gets_a_clear_error_not_a_crash():
    m = gd.load(shared_mesh_path("truck.obj"))
    with pytest.raises(gd.MeshError, match="edge"):
        gd.ExactSolver(m)


# --- exact shortest polylines -------------------------------------------------------------

def _polyline_checks(m, path, source, target, expected_length):
    assert path.points[0] == pytest.approx(m.vertices[source], abs=1e-12)
    assert path.points[-1] == pytest.approx(m.vertices[target], abs=1e-12)
    assert path.length == pytest.approx(expected_length, rel=1e-9, abs=1e-12)
    steps = np.linalg.norm(np.diff(path.points, axis=0), axis=1)
    assert path.length == pytest.approx(steps.sum(), rel=1e-12)
    # Every point lies on the surface: its face and barycentric coordinates rebuild it.
    sp = path.surface_points
    rebuilt = np.einsum("kc,kcd->kd", sp.barycentric, m.vertices[m.faces[sp.faces]])
    np.testing.assert_allclose(rebuilt, path.points, atol=1e-12)


@pytest.mark.parametrize("make", [
    lambda: gd.examples.plane_with_hole(26),  # bends at the hole's corners
    lambda: gd.examples.cylinder(24, 9),  # runs along the boundary rim too
    lambda: gd.examples.cone(24, 6),
    lambda: gd.examples.plane_grid(12, 12, jitter=0.25, seed=4)])
def test_exact_paths_have_the_analytic_length(make):
    m = make()
    source = 0
    truth = m.analytic_distance(source)
    solver = gd.ExactSolver(m)
    solver.distance(source)
    for target in range(1, m.n_vertices):
        _polyline_checks(m, solver.path_to(target), source, target, truth[target])


@pytest.mark.parametrize("make", [lambda: gd.examples.icosphere(3), lambda: gd.examples.torus()])
def test_exact_paths_on_curved_meshes_have_the_exact_length(make):
    # Rays graze vertices here (symmetric meshes): the straight walks must still land on the bends.
    m = make()
    for source in (0, m.n_vertices // 2):
        solver = gd.ExactSolver(m)
        d = solver.distance(source)
        for target in range(m.n_vertices):
            if target != source:
                _polyline_checks(m, solver.path_to(target), source, target, d[target])


def test_exact_path_bends_only_at_saddle_or_boundary_vertices():
    m = gd.examples.plane_with_hole(26)
    solver = gd.ExactSolver(m)
    solver.distance(0)
    path = solver.path_to(m.n_vertices - 1)  # the far corner: the path wraps the hole
    v = path.points
    turn = np.cross(v[1:-1] - v[:-2], v[2:] - v[1:-1])[:, 2]
    bends = v[1:-1][np.abs(turn) > 1e-12]
    corners = {(0.4, 0.4), (0.4, 0.6), (0.6, 0.4), (0.6, 0.6)}
    assert len(bends) >= 1
    assert {tuple(np.round(b[:2], 9)) for b in bends} <= corners


def test_geodesic_path_exact_method_and_face_point_targets():
    m = gd.examples.plane_with_hole(26)
    target = m.n_vertices - 1
    path = gd.geodesic_path(m, 0, target, method="exact")
    assert path.length == pytest.approx(m.analytic_distance(0)[target], rel=1e-9)
    # A face-point target: the path ends on it, no shorter than the straight-line distance.
    f = m.n_faces // 3
    point = gd.SurfacePoint(f, np.array([0.2, 0.3, 0.5]))
    p = gd.geodesic_path(m, 0, point, method="exact")
    xyz = np.array([0.2, 0.3, 0.5]) @ m.vertices[m.faces[f]]
    assert p.points[-1] == pytest.approx(xyz, abs=1e-12)
    assert p.length >= np.linalg.norm(xyz - m.vertices[0]) - 1e-12


def test_exact_path_needs_a_query_first_and_a_reachable_target():
    m = gd.examples.plane_grid(5, 5)
    solver = gd.ExactSolver(m)
    with pytest.raises(gd.InputError, match="first"):
        solver.path_to(3)
    solver.distance(0, max_distance=0.3)
    with pytest.raises(gd.InputError, match="not reachable"):
        solver.path_to(24)
    with pytest.raises(gd.InputError):
        solver.path_to(99)


def test_exact_paths_on_shared_meshes_match_the_exact_distance():
    m = gd.load(shared_mesh_path("spot.obj"))
    solver = gd.ExactSolver(m)
    d = solver.distance(0)
    for target in np.random.default_rng(3).choice(m.n_vertices, 40, replace=False):
        if target:
            assert solver.path_to(int(target)).length == pytest.approx(d[target], rel=1e-9)


def test_exact_paths_from_a_face_point_start_on_it():
    m = gd.examples.plane_with_hole(26)
    bary = np.array([0.2, 0.3, 0.5])
    solver = gd.ExactSolver(m)
    d = solver.distance(gd.SurfacePoint(7, bary))
    start = bary @ m.vertices[m.faces[7]]
    for target in range(0, m.n_vertices, 7):
        path = solver.path_to(target)
        assert path.points[0] == pytest.approx(start, abs=1e-12)
        assert path.length == pytest.approx(d[target], rel=1e-12, abs=1e-13)


@pytest.mark.parametrize("make", [lambda: gd.examples.icosphere(3), lambda: gd.examples.torus(),
                                  lambda: gd.examples.plane_with_hole(26)])
def test_point_to_point_pruning_keeps_exact_answers_and_paths(make):
    # Windows whose nearest point plus the straight distance to the target exceed the graph
    # distance are dropped: the target's distance and path must stay exact, with far fewer windows.
    m = make()
    rng = np.random.default_rng(5)
    sources = [0, gd.SurfacePoint(11, np.array([0.1, 0.6, 0.3]))]
    for source in sources:
        solver = gd.ExactSolver(m)
        full = solver.distance(source)
        full_windows = solver.last_windows
        for target in rng.choice(m.n_vertices, 12, replace=False):
            d = solver.distance(source, targets=[int(target)])
            assert d[target] == pytest.approx(full[target], rel=1e-12, abs=1e-14)
            assert solver.path_to(int(target)).length == pytest.approx(full[target], rel=1e-9, abs=1e-12)
            assert solver.last_windows <= full_windows
        mid = int(np.argsort(full)[m.n_vertices // 3])
        solver.distance(source, targets=[mid])
        assert solver.last_windows < 0.5 * full_windows


def test_distance_at_surface_points():
    rng = np.random.default_rng(0)
    plane = gd.examples.plane_grid(21, 21, jitter=0.2)
    solver = gd.ExactSolver(plane)
    solver.distance([0, 200])
    pts = gd.SurfacePoints(rng.integers(0, plane.n_faces, 20), rng.dirichlet([1, 1, 1], 20))
    P = pts.positions(plane)
    straight = np.minimum(np.linalg.norm(P - plane.vertices[0], axis=1), np.linalg.norm(P - plane.vertices[200], axis=1))
    np.testing.assert_allclose(solver.distance_at(pts), straight, rtol=1e-12, atol=1e-14)  # flat: straight lines
    assert solver.distance_at([7])[0] == solver.distance([0, 200])[7]
    # On a sphere: inside the triangle-inequality bracket of the corners, near the great circle.
    sphere = gd.examples.icosphere(4)
    s = gd.ExactSolver(sphere)
    dv = s.distance(0)
    pts = gd.SurfacePoints(rng.integers(0, sphere.n_faces, 20), rng.dirichlet([1, 1, 1], 20))
    P, C = pts.positions(sphere), sphere.faces[pts.faces]
    d = s.distance_at(pts)
    gap = np.linalg.norm(sphere.vertices[C] - P[:, None], axis=2)
    assert np.all(d >= np.max(dv[C] - gap, axis=1) - 1e-12) and np.all(d <= np.min(dv[C] + gap, axis=1) + 1e-12)
    great = np.arccos(np.clip(P @ sphere.vertices[0] / np.linalg.norm(P, axis=1), -1, 1))
    assert np.abs(d - great).max() < 5e-3
    with pytest.raises(gd.InputError, match="first"):
        gd.ExactSolver(sphere).distance_at([0])


@pytest.mark.parametrize("make", [lambda: gd.examples.plane_grid(20, 20, jitter=0.3, seed=1),
                                  lambda: gd.examples.cylinder(32, 9), lambda: gd.examples.plane_with_hole(26)])
def test_face_point_targets_get_exact_paths(make):
    m = make()
    solver = gd.ExactSolver(m)
    rng = np.random.default_rng(7)
    for src in (0, m.n_vertices // 2):
        solver.distance(src)
        for f in rng.choice(m.n_faces, 5, replace=False):
            b = rng.dirichlet([2, 2, 2])
            point = gd.SurfacePoint(int(f), b)
            path = solver.path_to(point)
            truth = solver.distance_at(point)[0]  # exact by symmetry (vertex sources)
            assert path.length == pytest.approx(truth, rel=1e-11)
            assert path.points[0] == pytest.approx(m.vertices[src], abs=1e-12)
            assert path.points[-1] == pytest.approx(b @ m.vertices[m.faces[f]], abs=1e-12)
    if m.analytic_is_exact:  # and the closed form itself
        solver.distance(0)
        point = gd.SurfacePoint(m.n_faces // 2, [0.2, 0.3, 0.5])
        corners = m.faces[m.n_faces // 2]
        truth = m.analytic_distance(0)[corners]
        path = solver.path_to(point)
        # The analytic distance is piecewise-smooth: bracket by the corners plus the in-face legs.
        legs = np.linalg.norm(m.vertices[corners] - np.array([0.2, 0.3, 0.5]) @ m.vertices[corners], axis=1)
        assert np.max(truth - legs) - 1e-12 <= path.length <= np.min(truth + legs) + 1e-12


def test_face_point_target_with_a_face_point_source_is_an_upper_bound():
    m = gd.examples.plane_grid(15, 15, jitter=0.2, seed=3)
    src = gd.SurfacePoint(40, [0.3, 0.3, 0.4])
    solver = gd.ExactSolver(m)
    solver.distance(src)
    s_xyz = np.array([0.3, 0.3, 0.4]) @ m.vertices[m.faces[40]]
    same = solver.path_to(gd.SurfacePoint(40, [0.6, 0.2, 0.2]))  # the same face: the straight segment
    assert same.length == pytest.approx(np.linalg.norm(np.array([0.6, 0.2, 0.2]) @ m.vertices[m.faces[40]] - s_xyz))
    far = solver.path_to(gd.SurfacePoint(300, [0.2, 0.5, 0.3]))
    t_xyz = np.array([0.2, 0.5, 0.3]) @ m.vertices[m.faces[300]]
    straight = np.linalg.norm(t_xyz - s_xyz)  # the plane: the exact distance
    assert straight - 1e-12 <= far.length <= straight * 1.1  # through a corner of the source face
    assert far.points[0] == pytest.approx(s_xyz, abs=1e-12) and far.points[-1] == pytest.approx(t_xyz, abs=1e-12)


def test_local_queries_reuse_scratch_without_leaking_state():
    # Sweeps keep their per-half-edge scratch per thread and reset what they wrote: a local query
    # after other meshes' local queries (same half-edge count) must equal one after a full sweep
    # (which releases the scratch), and the full sweep's values below the radius.
    a = gd.examples.plane_grid(20, 20, jitter=0.3, seed=1)
    b = gd.examples.plane_grid(20, 20, jitter=0.3, seed=2)
    sa, sb = gd.ExactSolver(a), gd.ExactSolver(b)
    r = 0.3
    for v in (0, 57, 210):
        sa.distance(v, max_distance=r)
    after_local = sb.distance(5, max_distance=r)
    full = sb.distance(5)
    after_full = sb.distance(5, max_distance=r)
    np.testing.assert_array_equal(after_local, after_full)
    near = full <= r
    np.testing.assert_array_equal(after_local[near], full[near])
    assert np.all(np.isinf(after_local[~near]))
