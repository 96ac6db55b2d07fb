"""FlipOut geodesics: analytic lengths on developable meshes, exactness against the exact solver,
loops, networks, termination, the surface polyline, and potpourri3d where installed."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import geodesia as gd
from geodesia import examples as ex


def _polyline_checks(mesh, path):
    """Polyline length = intrinsic length; consecutive points lie in a common face."""
    seg = np.linalg.norm(np.diff(path.points, axis=0), axis=1).sum()
    if path.closed:
        seg += np.linalg.norm(path.points[-1] - path.points[0])
    assert seg == pytest.approx(path.length, rel=1e-9)
    faces, bary = path.surface_points.faces, path.surface_points.barycentric
    support = [set(int(v) for v in mesh.faces[f][b > 1e-12]) for f, b in zip(faces, bary)]
    for a, b in zip(support[:-1], support[1:]):
        both = a | b
        assert any(both <= set(int(v) for v in mesh.faces[f]) for f in mesh.vertex_faces(next(iter(a)))), (a, b)


@pytest.mark.parametrize("jitter", [0.0, 0.25])
def test_flat_plane_gives_the_straight_segment(jitter):
    mesh = ex.plane_grid(17, 13, jitter=jitter, seed=3)
    solver = gd.FlipGeodesicSolver(mesh)
    rng = np.random.default_rng(0)
    for a, b in rng.integers(0, mesh.n_vertices, (12, 2)):
        if a == b:
            continue
        p = solver.path(int(a), int(b))
        assert p.length == pytest.approx(mesh.analytic_distance(int(a))[b], rel=1e-9)
        assert p.max_bend < 1e-9
        _polyline_checks(mesh, p)


@pytest.mark.parametrize("make", [lambda: ex.cylinder(24, 9), lambda: ex.cone(24, 8)])
def test_developable_meshes_match_the_unrolled_line(make):
    mesh = make()
    solver = gd.FlipGeodesicSolver(mesh)
    d = mesh.analytic_distance(1)
    for t in np.linspace(2, mesh.n_vertices - 1, 9).astype(int):
        if not np.isfinite(d[t]):
            continue
        p = solver.path(1, int(t), start="exact")
        assert p.length == pytest.approx(d[t], rel=1e-9)
        _polyline_checks(mesh, p)


def test_never_below_exact_and_exact_start_is_global():
    mesh = ex.icosphere(3)
    exact = gd.ExactSolver(mesh).distance(0)
    solver = gd.FlipGeodesicSolver(mesh)
    for t in (7, 100, 321, 555):
        dij = solver.path(0, t)
        fm = solver.path(0, t, start="fast_marching")
        glob = solver.path(0, t, start="exact")
        assert dij.length >= exact[t] * (1 - 1e-9)
        assert fm.length <= dij.length * (1 + 1e-12)
        assert glob.length == pytest.approx(exact[t], rel=1e-9)
        assert gd.geodesic_path(mesh, 0, t, method="flip").length == pytest.approx(exact[t], rel=1e-9)


def test_queries_do_not_interfere():
    mesh = ex.icosphere(2)
    solver = gd.FlipGeodesicSolver(mesh)
    first = solver.path(0, 100)
    with pytest.warns(gd.GeodesiaWarning, match="shrank"):
        solver.loop([0, 50, 100])
    again = solver.path(0, 100)
    assert again.length == first.length
    np.testing.assert_array_equal(again.points, first.points)


def test_torus_loop_slides_to_the_inner_equator():
    n, m, R, r = 32, 16, 1.0, 0.3
    mesh = ex.torus(n, m, major_radius=R, minor_radius=r)
    top = [(m // 4) * n + i for i in range(n)]  # the top circle is not a geodesic
    loop = gd.FlipGeodesicSolver(mesh).loop(top)
    assert loop.closed
    assert loop.length == pytest.approx(n * 2 * (R - r) * np.sin(np.pi / n), rel=1e-9)
    assert set(loop.vertices.tolist()) == {(m // 2) * n + i for i in range(n)}
    _polyline_checks(mesh, loop)


def test_loop_around_the_tube():
    n, m, r = 24, 12, 0.3
    mesh = ex.torus(n, m, minor_radius=r)
    meridian = [j * n for j in range(m)]
    polygon = np.linalg.norm(np.diff(mesh.vertices[meridian + [0]], axis=0), axis=1).sum()
    loop = gd.FlipGeodesicSolver(mesh).loop(meridian)
    assert loop.closed and loop.length <= polygon + 1e-12
    assert loop.length == pytest.approx(2 * np.pi * r, rel=0.03)  # the smooth meridian


def test_contractible_loop_terminates():
    mesh = ex.icosphere(3)
    ring = [int(v) for v in mesh.vertex_neighbors(0)]
    with pytest.warns(gd.GeodesiaWarning, match="shrank to a point"):
        loop = gd.FlipGeodesicSolver(mesh).loop(ring)
    assert loop.length == 0 and len(loop.points) == 0
    # With a floor, it stops once it is short enough: a square ring on a flat disk.
    grid = ex.plane_grid(9, 9)
    c = grid.vertices[:, :2] - 0.5
    ring = np.flatnonzero(np.isclose(np.abs(c).max(1), 0.25))
    ring = [int(v) for v in ring[np.argsort(np.arctan2(c[ring, 1], c[ring, 0]))]]
    start = np.linalg.norm(np.diff(grid.vertices[ring + ring[:1]], axis=0), axis=1).sum()
    with pytest.warns(gd.GeodesiaWarning, match="shrank"):
        stopped = gd.FlipGeodesicSolver(grid).shorten(ring, closed=True)
    floor = gd.FlipGeodesicSolver(grid).loop(ring, min_relative_length=0.5)
    assert stopped.length == 0  # a flat disk: the loop vanishes
    assert 0 < floor.length < 0.5 * start and floor.iterations > 0


def test_saddle_path_stays_and_cone_path_moves():
    # A flat grid with one vertex raised: a cone (Θ < 2π); a path through it slides off.
    mesh = ex.plane_grid(9, 9)
    v = mesh.vertices.copy()
    v[40, 2] = 0.2
    bump = gd.TriangleMesh(v, mesh.faces)
    solver = gd.FlipGeodesicSolver(bump)
    through = solver.shorten([36, 37, 38, 39, 40, 41, 42, 43, 44])
    assert 40 not in through.vertices.tolist()
    assert through.length < 1.0 - 1e-6 + np.linalg.norm(v[40] - v[39]) * 2
    # A saddle: the vertex pushed down... a monkey-saddle-like ring raised around 40 instead.
    w = mesh.vertices.copy()
    w[[31, 49], 2] = 0.15
    w[[39, 41], 2] = -0.15
    saddle = gd.TriangleMesh(w, mesh.faces)
    assert saddle.vertex_angle_sums[40] > 2 * np.pi
    stay = gd.FlipGeodesicSolver(saddle).shorten([39, 40, 41])
    assert stay.vertices.tolist() == [39, 40, 41] and stay.iterations == 0


def test_network_pins_junctions():
    mesh = ex.icosphere(3)
    solver = gd.FlipGeodesicSolver(mesh)
    exact = gd.ExactSolver(mesh).distance(0)
    paths = solver.network([[0, 200], [0, 400], [200, 400]])
    assert len(paths) == 3
    for p, (a, b) in zip(paths, [(0, 200), (0, 400), (200, 400)]):
        assert p.vertices[0] == a and p.vertices[-1] == b
        assert p.length >= gd.ExactSolver(mesh).distance(a)[b] * (1 - 1e-9)
        assert p.max_bend < 1e-9
    assert paths[0].length >= exact[200] * (1 - 1e-9)


def test_path_through_pins_waypoints_and_cancels_spikes():
    mesh = ex.plane_grid(11, 11)
    solver = gd.FlipGeodesicSolver(mesh)
    pinned = solver.path_through([0, 60, 10])
    assert 60 in pinned.vertices.tolist()
    d = mesh.analytic_distance(60)
    assert pinned.length == pytest.approx(d[0] + d[10], rel=1e-9)
    # Out and back: an unpinned waypoint spike cancels; the result is the straight segment.
    free = solver.path_through([0, 60, 0, 120], pin=False)
    assert free.length == pytest.approx(mesh.analytic_distance(0)[120], rel=1e-9)
    assert gd.flip_geodesic(mesh, [0, 120]).length == pytest.approx(free.length)


def test_boundary_path_wraps_the_hole():
    mesh = ex.plane_with_hole(21)
    d = mesh.analytic_distance(0)
    far = int(np.argmax(np.where(np.isfinite(d), d, -1)))
    p = gd.FlipGeodesicSolver(mesh).path(0, far, start="exact")
    assert p.length == pytest.approx(d[far], rel=1e-9)


def test_bad_input_is_named():
    mesh = ex.icosphere(1)
    solver = gd.FlipGeodesicSolver(mesh)
    with pytest.raises(gd.InputError, match="out of range"):
        solver.path(0, 10_000)
    with pytest.raises(gd.InputError, match="same vertex"):
        solver.path(3, 3)
    with pytest.raises(gd.InputError, match="at least 2"):
        solver.path_through([1])
    with pytest.raises(gd.InputError, match="start"):
        solver.path(0, 5, start="heat")
    with pytest.raises(gd.InputError):
        solver.path(0.5, 3)
    two = gd.TriangleMesh(np.vstack([mesh.vertices, mesh.vertices + 5]),
                          np.vstack([mesh.faces, mesh.faces + mesh.n_vertices]))
    with pytest.raises(gd.InputError, match="cannot be reached"):
        gd.FlipGeodesicSolver(two).path(0, mesh.n_vertices)
    book = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with pytest.raises(gd.MeshError, match="manifold"):
        gd.FlipGeodesicSolver(book)
    with pytest.raises(gd.InputError, match="vertex index"):
        gd.geodesic_path(mesh, gd.SurfacePoint(0, [0.2, 0.3, 0.5]), 3, method="flip")


def test_unreferenced_vertices_are_ignored():
    base = ex.icosphere(2)
    mesh = gd.TriangleMesh(np.vstack([base.vertices, [[9.0, 9.0, 9.0]]]), base.faces)
    solver = gd.FlipGeodesicSolver(mesh)
    assert solver.path(0, 50).length == pytest.approx(gd.FlipGeodesicSolver(base).path(0, 50).length)
    with pytest.raises(gd.InputError, match="on no face"):
        solver.path(0, base.n_vertices)


def test_matches_potpourri3d_from_the_same_dijkstra_start():
    pp3d = pytest.importorskip("potpourri3d")
    mesh = ex.torus(40, 20)
    theirs = pp3d.EdgeFlipGeodesicSolver(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    ours = gd.FlipGeodesicSolver(mesh)
    for a, b in [(0, 410), (5, 777), (12, 300)]:
        pts = theirs.find_geodesic_path(a, b)
        length = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
        assert ours.path(a, b).length == pytest.approx(length, rel=1e-6)
    loop = [int(v) for v in range(0, 40)]
    pts = theirs.find_geodesic_loop(loop)
    length = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1).sum()
    assert ours.loop(loop).length == pytest.approx(length, rel=1e-6)


def _cubic(P, ts):
    from math import comb

    return sum(comb(3, k) * np.outer((1 - ts) ** (3 - k) * ts**k, P[k]) for k in range(4))


def test_bezier_on_a_plane_is_the_cubic():
    mesh = ex.plane_grid(41, 41, jitter=0.2, seed=1)
    V = mesh.vertices
    ctrl = [int(np.argmin(np.linalg.norm(V[:, :2] - np.array(p), axis=1)))
            for p in [(0.1, 0.1), (0.3, 0.9), (0.8, 0.95), (0.9, 0.2)]]
    solver = gd.FlipGeodesicSolver(mesh)
    before = solver.path(0, 1600)
    lengths = []
    for rounds in (1, 3, 5):
        polygon, on_curve = solver.bezier(ctrl, rounds)
        assert len(on_curve) == 2**rounds + 1
        expected = _cubic(V[ctrl], np.linspace(0, 1, 2**rounds + 1))
        np.testing.assert_allclose(on_curve.positions(mesh), expected, atol=1e-9)
        _polyline_checks(mesh, polygon)
        lengths.append(polygon.length)
    # The control polygons shrink towards the curve's arc length (≈ 1.5167 here).
    assert lengths[0] > lengths[1] > lengths[2] > 1.5165
    # Queries after a Bézier (vertex insertions) see the untouched mesh.
    after = solver.path(0, 1600)
    np.testing.assert_array_equal(after.points, before.points)


def test_bezier_on_a_cylinder_is_the_unrolled_cubic():
    R, n_around = 1.0, 48
    mesh = ex.cylinder(n_around, 17, radius=R, height=2.0)
    V = mesh.vertices
    angle = np.arctan2(V[:, 1], V[:, 0])
    ctrl = [int(np.argmin((angle - a) ** 2 + (V[:, 2] - z) ** 2))
            for a, z in [(0.0, 0.2), (0.5, 1.8), (1.2, 1.7), (1.6, 0.3)]]
    _, on_curve = gd.FlipGeodesicSolver(mesh).bezier(ctrl, 3)
    # Unroll: arc length around the polygonal cylinder (flat strips) and height.
    def unroll(p):
        a = np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi)
        k = np.floor(a / (2 * np.pi / n_around))
        side = 2 * R * np.sin(np.pi / n_around)
        c0 = np.stack([np.cos(k * 2 * np.pi / n_around), np.sin(k * 2 * np.pi / n_around)], 1) * R
        return np.stack([k * side + np.linalg.norm(p[:, :2] - c0, axis=1), p[:, 2]], 1)

    expected = _cubic(unroll(V[ctrl]), np.linspace(0, 1, 9))
    np.testing.assert_allclose(unroll(on_curve.positions(mesh)), expected, atol=1e-9)


def test_bezier_bad_input():
    solver = gd.FlipGeodesicSolver(ex.icosphere(1))
    with pytest.raises(gd.InputError, match="subdivisions"):
        solver.bezier([0, 5, 9], 13)
    with pytest.raises(gd.InputError, match="at least 2"):
        solver.bezier([0], 2)
    with pytest.raises(gd.InputError, match="differ"):
        solver.bezier([0, 0, 5], 2)
