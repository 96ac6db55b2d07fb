"""Straightest geodesics and the exponential map."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd


def test_plane_traces_are_straight_segments():
    m = gd.examples.plane_grid(21, 21, jitter=0.3, seed=3)
    p = gd.SurfacePoint(100, [0.3, 0.3, 0.4])
    d = np.array([1.0, 0.5, 0.0])
    r = gd.trace_geodesic(m, p, d, 0.5)
    np.testing.assert_allclose(r.path.points[-1], p.position(m) + 0.5 * d / np.linalg.norm(d), atol=1e-12)
    assert r.length == pytest.approx(0.5) and not r.hit_boundary
    np.testing.assert_allclose(r.end_direction, d / np.linalg.norm(d), atol=1e-12)
    # Every crossing lies on the segment.
    pts = r.path.points - p.position(m)
    assert np.abs(pts[:, 0] * d[1] - pts[:, 1] * d[0]).max() < 1e-12
    # From a vertex, and through vertices along a grid diagonal.
    g = gd.examples.plane_grid(11, 11)
    r = gd.trace_geodesic(g, 0, [1, 1, 0], 0.9)
    np.testing.assert_allclose(r.path.points[-1], [0.9 / np.sqrt(2)] * 2 + [0], atol=1e-12)


def test_boundary_stops_the_trace():
    m = gd.examples.plane_grid(11, 11)
    r = gd.trace_geodesic(m, 60, [1, 0, 0], 5.0)
    assert r.hit_boundary and r.length == pytest.approx(0.5)


def test_cylinder_geodesics_unroll():
    c = gd.examples.cylinder(32, 9, radius=1.0, height=2.0)
    p = gd.SurfacePoint(100, [0.3, 0.3, 0.4])
    x = p.position(c)
    up = gd.trace_geodesic(c, p, [0, 0, 1], 0.5)
    np.testing.assert_allclose(up.path.points[-1], x + [0, 0, 0.5], atol=1e-12)
    # Around: the polygon's perimeter brings the trace back to its start.
    tangent = np.cross([0, 0, 1], x)
    perimeter = 32 * 2 * np.sin(np.pi / 32)
    around = gd.trace_geodesic(c, p, tangent, perimeter)
    np.testing.assert_allclose(around.path.points[-1], x, atol=1e-9)


def test_sphere_great_circle_reaches_the_antipode():
    s = gd.examples.icosphere(5)
    p = gd.SurfacePoint(0, [0.3, 0.3, 0.4])
    x = p.position(s)
    r = gd.trace_geodesic(s, p, np.cross(x, [0, 0, 1]), np.pi)
    end = r.path.points[-1]
    assert np.linalg.norm(end / np.linalg.norm(end) + x / np.linalg.norm(x)) < 0.05


def test_exp_map_and_errors():
    m = gd.examples.plane_grid(11, 11)
    v = np.array([[0.1, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.0]])
    np.testing.assert_allclose(gd.exp_map(m, 60, v), m.vertices[60] + v, atol=1e-12)
    with pytest.raises(gd.InputError, match="direction"):
        gd.trace_geodesic(m, 60, [0, 0, 0], 1.0)
    with pytest.raises(gd.InputError, match="length"):
        gd.trace_geodesic(m, 60, [1, 0, 0], -1.0)
    with pytest.raises(ValueError, match="normal"):
        gd.trace_geodesic(m, gd.SurfacePoint(3, [0.3, 0.3, 0.4]), [0, 0, 1], 1.0)


def test_batched_traces_match_single_ones():
    m = gd.examples.icosphere(3)
    rng = np.random.default_rng(0)
    faces = rng.integers(0, m.n_faces, 20)
    bary = rng.dirichlet([1, 1, 1], 20)
    dirs = rng.normal(size=(20, 3))
    batch = gd.trace_geodesics(m, gd.SurfacePoints(faces, bary), dirs, 1.0)
    for i in range(20):
        single = gd.trace_geodesic(m, gd.SurfacePoint(int(faces[i]), bary[i]), dirs[i], 1.0)
        np.testing.assert_allclose(batch.end_point[i].position(m), single.path.points[-1], atol=1e-12)
    p = gd.SurfacePoint(3, [0.2, 0.3, 0.5])
    v = rng.normal(size=(5, 3)) * 0.3
    ends = gd.exp_map(m, p, v)
    for e, vi in zip(ends, v):
        np.testing.assert_allclose(e, gd.trace_geodesic(m, p, vi, np.linalg.norm(vi)).path.points[-1], atol=1e-12)
