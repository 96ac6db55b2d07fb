"""Martínez–Velho–Carvalho path correction: straight lines on developable meshes from any start,
monotone shortening, the three vertex types, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd
from geodesia import examples as ex


def _vertex_path(mesh, vertices):
    return gd.Path.on_surface(mesh, gd.SurfacePoints.from_vertices(mesh, vertices))


@pytest.mark.parametrize("method", ["graph", "fast_marching", "heat"])
def test_jittered_plane_becomes_the_straight_segment(method):
    mesh = ex.plane_grid(21, 21, jitter=0.2)
    for a, b in [(0, 440), (3, 400), (25, 300)]:
        start = gd.geodesic_path(mesh, a, b, method=method)
        fixed = gd.correct_path(mesh, start)
        assert fixed.length == pytest.approx(mesh.analytic_distance(a)[b], rel=1e-9)
        assert fixed.length <= start.length + 1e-12
        assert fixed.vertices.tolist() == [a, b]
        seg = np.linalg.norm(np.diff(fixed.points, axis=0), axis=1).sum()
        assert seg == pytest.approx(fixed.length, rel=1e-12)


@pytest.mark.parametrize("make", [lambda: ex.cylinder(24, 9), lambda: ex.cone(24, 8)])
def test_developable_meshes(make):
    mesh = make()
    d = mesh.analytic_distance(1)
    for t in np.linspace(2, mesh.n_vertices - 1, 7).astype(int):
        if not np.isfinite(d[t]):
            continue
        fixed = gd.geodesic_path(mesh, 1, int(t), method="correction")
        assert fixed.length == pytest.approx(d[t], rel=1e-9)


def test_never_below_exact_and_improves_graph_paths():
    mesh = ex.icosphere(3)
    exact = gd.ExactSolver(mesh).distance(0)
    for t in (100, 321, 555):
        start = gd.geodesic_path(mesh, 0, t, method="graph")
        fixed = gd.correct_path(mesh, start)
        assert exact[t] * (1 - 1e-9) <= fixed.length < start.length
        assert fixed.length == pytest.approx(exact[t], rel=0.01)


def test_vertex_types():
    grid = ex.plane_grid(9, 9)
    # Spherical (a raised vertex): always left.
    v = grid.vertices.copy()
    v[40, 2] = 0.2
    cone = gd.TriangleMesh(v, grid.faces)
    assert 40 not in gd.correct_path(cone, _vertex_path(cone, [38, 39, 40, 41, 42])).vertices.tolist()
    # Hyperbolic with both sides ≥ π: kept.
    w = grid.vertices.copy()
    w[[31, 49], 2] = 0.15
    w[[39, 41], 2] = -0.15
    saddle = gd.TriangleMesh(w, grid.faces)
    kept = gd.correct_path(saddle, _vertex_path(saddle, [39, 40, 41]))
    assert kept.vertices.tolist() == [39, 40, 41] and kept.max_bend == 0
    # Euclidean: crossed (a bent path through a flat vertex straightens).
    flat = gd.correct_path(grid, _vertex_path(grid, [30, 40, 41]))
    assert flat.vertices.tolist() == [30, 41]
    assert flat.length == pytest.approx(np.linalg.norm(grid.vertices[30] - grid.vertices[41]), rel=1e-12)


def test_face_point_ends():
    mesh = ex.plane_grid(11, 11, jitter=0.1)
    a, b = gd.SurfacePoint(3, [0.2, 0.3, 0.5]), gd.SurfacePoint(180, [0.6, 0.2, 0.2])
    fixed = gd.geodesic_path(mesh, a, b, method="correction")
    assert fixed.length == pytest.approx(np.linalg.norm(a.position(mesh) - b.position(mesh)), rel=1e-9)


def test_bad_input():
    mesh = ex.plane_grid(5, 5)
    with pytest.raises(gd.InputError, match="Path"):
        gd.correct_path(mesh, [0, 1, 2])
    with pytest.raises(gd.InputError, match="share no face"):
        gd.correct_path(mesh, _vertex_path(mesh, [0, 24]))
    with pytest.raises(gd.InputError, match="at least two"):
        gd.correct_path(mesh, _vertex_path(mesh, [3]))
