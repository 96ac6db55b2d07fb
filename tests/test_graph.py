"""Graph (Dijkstra) distances against scipy.sparse.csgraph, invariants, paths and the pernicious grid."""

from __future__ import annotations

import threading

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra as scipy_dijkstra

import geodesia as gd
from conftest import two_components


def scipy_distances(mesh, sources):
    return scipy_dijkstra(mesh.adjacency_matrix, indices=sources, min_only=True)


def test_matches_scipy(example_mesh):
    m = example_mesh
    for s in [0, m.n_vertices // 2, m.n_vertices - 1]:
        d = gd.distance(m, s, method="graph")
        np.testing.assert_allclose(d, scipy_distances(m, [s]), rtol=1e-12, atol=0)


def test_multi_source_is_min_of_single_sources(example_mesh):
    m = example_mesh
    sources = [0, m.n_vertices // 3, m.n_vertices - 1]
    solver = gd.GraphSolver(m)
    single = np.array([solver.distance(s) for s in sources])
    result = solver.propagate(sources)
    np.testing.assert_allclose(result.distance, single.min(axis=0), rtol=1e-12)
    np.testing.assert_allclose(result.distance, scipy_distances(m, sources), rtol=1e-12)
    # The nearest-source label points at a source achieving the minimum.
    chosen = single[result.nearest_source, np.arange(m.n_vertices)]
    np.testing.assert_allclose(chosen, result.distance, rtol=1e-12)


def test_surface_point_source_matches_augmented_scipy_graph():
    m = gd.examples.plane_grid(6, 5, jitter=0.3, seed=1)
    face, bary = 7, np.array([0.2, 0.5, 0.3])
    point = bary @ m.vertices[m.faces[face]]
    # Add the point as vertex n joined to its face's corners.
    n = m.n_vertices
    corners = m.faces[face]
    w = np.linalg.norm(m.vertices[corners] - point, axis=1)
    a = m.adjacency_matrix.tolil()
    a.resize((n + 1, n + 1))
    for c, wc in zip(corners, w):
        a[n, c] = a[c, n] = wc
    expected = scipy_dijkstra(a.tocsr(), indices=n)[:n]
    d = gd.distance(m, gd.SurfacePoint(face, bary))
    np.testing.assert_allclose(d, expected, rtol=1e-12)


def test_zero_at_sources_nonnegative_and_lipschitz(example_mesh):
    m = example_mesh
    d = gd.distance(m, [0, 3])
    assert d[0] == 0 and d[3] == 0 and np.all(d >= 0)
    e = m.edges
    assert np.all(np.abs(d[e[:, 0]] - d[e[:, 1]]) <= m.edge_lengths * (1 + 1e-12))


def test_graph_bounds_exact_distance_from_above(example_mesh):
    m = example_mesh
    if not (m.has_analytic_distance and m.analytic_is_exact):
        pytest.skip("no exact oracle")
    for s in [0, m.n_vertices // 2]:
        assert np.all(gd.distance(m, s) >= m.analytic_distance(s) * (1 - 1e-12) - 1e-12)


def test_scaling_and_rigid_motion():
    m = gd.examples.torus(12, 8)
    d = gd.distance(m, 5)
    scaled = gd.TriangleMesh(3.5 * m.vertices, m.faces)
    np.testing.assert_allclose(gd.distance(scaled, 5), 3.5 * d, rtol=1e-12)
    q, _ = np.linalg.qr(np.random.default_rng(0).normal(size=(3, 3)))
    moved = gd.TriangleMesh(m.vertices @ q.T + [1, -2, 3], m.faces)
    np.testing.assert_allclose(gd.distance(moved, 5), d, rtol=1e-9)


def test_vertex_permutation_invariance():
    m = gd.examples.icosphere(2)
    perm = np.random.default_rng(1).permutation(m.n_vertices)
    inv = np.argsort(perm)
    permuted = gd.TriangleMesh(m.vertices[perm], inv[m.faces])
    d = gd.distance(m, 10)
    np.testing.assert_allclose(gd.distance(permuted, int(inv[10]))[inv], d, rtol=1e-12)


def test_unreachable_and_unreferenced_are_inf():
    m = two_components()
    d = gd.distance(m, 0)
    assert np.all(np.isfinite(d[:4])) and np.all(np.isinf(d[4:]))
    lonely = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [9, 9, 9]], [[0, 1, 2]])
    d = gd.distance(lonely, 0)
    assert np.isinf(d[3]) and not np.isnan(d).any()
    assert gd.distance(lonely, 3).tolist() == [np.inf, np.inf, np.inf, 0.0]


def test_non_manifold_meshes_work():
    from conftest import fin, two_triangles_bowtie

    np.testing.assert_allclose(gd.distance(fin(), 2), scipy_distances(fin(), [2]), rtol=1e-12)
    np.testing.assert_allclose(gd.distance(two_triangles_bowtie(), 1), scipy_distances(two_triangles_bowtie(), [1]))


def test_max_distance():
    m = gd.examples.plane_grid(11, 11)
    full = gd.distance(m, 0)
    d = gd.distance(m, 0, max_distance=0.5)
    inside = full <= 0.5
    np.testing.assert_array_equal(d[inside], full[inside])
    assert np.all(np.isinf(d[~inside]))
    with pytest.raises(gd.InputError, match="max_distance must be >= 0"):
        gd.distance(m, 0, max_distance=-1)
    with pytest.raises(gd.InputError, match="max_distance"):
        gd.distance(m, 0, max_distance="far")


def test_targets_stop_early_and_keep_exact_target_values():
    m = gd.examples.plane_grid(30, 30)
    full = gd.distance(m, 0)
    d = gd.distance(m, 0, targets=[31, 62])
    assert d[31] == full[31] and d[62] == full[62]
    assert np.isinf(d).sum() > m.n_vertices // 2  # the search stopped well before the far corner
    settled = np.isfinite(d)
    np.testing.assert_array_equal(d[settled], full[settled])


def test_path_length_equals_distance_and_follows_edges(example_mesh):
    m = example_mesh
    s, t = 0, m.n_vertices - 1
    path = gd.geodesic_path(m, s, t, method="graph")
    d = gd.distance(m, s)
    assert np.isclose(path.length, d[t], rtol=1e-12)
    assert np.isclose(np.linalg.norm(np.diff(path.points, axis=0), axis=1).sum(), path.length, rtol=1e-12)
    assert np.allclose(path.points[0], m.vertices[s]) and np.allclose(path.points[-1], m.vertices[t])
    assert np.allclose(path.surface_points.positions(m), path.points)
    assert not path.closed


def test_path_between_surface_points():
    m = gd.examples.plane_grid(6, 6)
    a, b = gd.SurfacePoint(0, [0.6, 0.2, 0.2]), gd.SurfacePoint(40, [0.1, 0.1, 0.8])
    path = gd.GraphSolver(m).path(a, b)
    assert np.allclose(path.points[0], a.position(m)) and np.allclose(path.points[-1], b.position(m))
    seg = np.linalg.norm(np.diff(path.points, axis=0), axis=1).sum()
    assert np.isclose(seg, path.length)
    # Same face: the straight segment.
    c = gd.SurfacePoint(0, [0.2, 0.2, 0.6])
    same = gd.GraphSolver(m).path(a, c)
    assert len(same) == 2 and np.isclose(same.length, np.linalg.norm(a.position(m) - c.position(m)))


def test_path_unreachable_raises():
    with pytest.raises(gd.InputError, match="not reachable"):
        gd.geodesic_path(two_components(), 0, 5)
    with pytest.raises(gd.InputError, match="unknown method"):
        gd.geodesic_path(two_components(), 0, 1, method="teleport")


def test_pernicious_grid_does_not_converge():
    """Seed 000: on a regular grid the graph distance keeps a fixed relative error under refinement."""
    errors = []
    for n in (9, 17, 33, 65):
        m = gd.examples.plane_grid(n, n)
        # A target along the direction (2, 1), which no grid edge follows.
        target = (n - 1) // 2 * n + (n - 1)
        d = gd.distance(m, 0)[target]
        exact = m.analytic_distance(0)[target]
        errors.append(d / exact - 1)
    assert np.allclose(errors, errors[0], rtol=1e-9)  # identical relative error at every resolution
    assert errors[-1] > 0.05


def test_releases_the_gil():
    """Queries from several threads give the same answers as one thread (and do not deadlock)."""
    m = gd.examples.icosphere(5)
    solver = gd.GraphSolver(m)
    expected = [solver.distance(s) for s in range(4)]
    results = [None] * 4

    def run(i):
        results[i] = solver.distance(i)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r, e in zip(results, expected):
        np.testing.assert_array_equal(r, e)


def test_deterministic():
    m = gd.examples.plane_grid(20, 20)
    a = gd.GraphSolver(m).propagate([0, 399])
    b = gd.GraphSolver(m).propagate([0, 399])
    np.testing.assert_array_equal(a.predecessor, b.predecessor)
    np.testing.assert_array_equal(a.nearest_source, b.nearest_source)


def test_unknown_method_and_bad_mesh():
    m = gd.examples.plane_grid(3, 3)
    with pytest.raises(gd.InputError, match="unknown method 'magic'"):
        gd.distance(m, 0, method="magic")
    with pytest.raises(gd.InputError, match="must be a TriangleMesh"):
        gd.GraphSolver("mesh.obj")


NO_HEURISTIC = (0, np.zeros((0, 3)), np.zeros(0), 0.0)


def test_core_graph_validates_seeds():
    from geodesia import _core

    m = gd.examples.plane_grid(3, 3)
    g = m.edge_graph
    i32 = lambda x: np.array(x, np.int32)  # noqa: E731
    with pytest.raises(ValueError, match="out of range"):
        g.dijkstra(i32([99]), np.zeros(1), i32([0]), np.inf, i32([]), *NO_HEURISTIC)
    with pytest.raises(ValueError, match="invalid"):
        g.dijkstra(i32([0]), np.array([np.nan]), i32([0]), np.inf, i32([]), *NO_HEURISTIC)
    with pytest.raises(ValueError, match="target"):
        g.dijkstra(i32([0]), np.zeros(1), i32([0]), np.inf, i32([-4]), *NO_HEURISTIC)
    with pytest.raises(ValueError, match="equal lengths"):
        g.dijkstra(i32([0, 1]), np.zeros(1), i32([0]), np.inf, i32([]), *NO_HEURISTIC)
    with pytest.raises(ValueError, match="edge weights"):
        _core.EdgeGraph(m.connectivity, np.ones(3))
    with pytest.raises(ValueError, match="edge weight"):
        _core.EdgeGraph(m.connectivity, np.full(m.n_edges, -1.0))
    with pytest.raises(ValueError, match="heuristic"):
        g.dijkstra(i32([0]), np.zeros(1), i32([0]), np.inf, i32([5]), 1, np.zeros((2, 3)), np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="heuristic"):
        g.dijkstra(i32([0]), np.zeros(1), i32([0]), np.inf, i32([5]), 7, np.zeros((0, 3)), np.zeros(0), 0.0)
    with pytest.raises(ValueError, match="targets"):
        g.dijkstra(i32([0]), np.zeros(1), i32([0]), np.inf, i32([]), 1, np.asarray(m.vertices), np.zeros(3), 0.0)
