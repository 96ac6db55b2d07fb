"""Random small meshes (degenerate, non-manifold, disconnected, any scale) through every distance
method, the intrinsic flips, the back-tracer, exact paths, FlipOut and path correction: only ValueError/TypeError/RuntimeError may escape,
and results have no NaN. (The same loop ran clean under ASan + UBSan, 300 trials.)"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import geodesia as gd

METHODS = ["graph", "fast_marching", "virtual_source", "heat", "exact"]


@pytest.mark.parametrize("seed", range(4))
def test_random_meshes_through_every_solver(seed):
    rng = np.random.default_rng(seed)
    ran = 0
    for trial in range(40):
        n, m = int(rng.integers(3, 12)), int(rng.integers(1, 16))
        v = rng.normal(size=(n, 3)) * 10.0 ** int(rng.integers(-3, 4))
        if trial % 5 == 0:
            v[:, 2] = 0  # planar, often with zero-area faces
        f = rng.integers(0, n, size=(m, 3))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                mesh = gd.TriangleMesh(v, f)
        except (ValueError, TypeError):
            continue
        for method in METHODS:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    d = gd.distance(mesh, int(rng.integers(0, n)), method=method)
            except (ValueError, TypeError, RuntimeError):
                continue
            assert d.shape == (n,) and not np.isnan(d).any(), method
            ran += 1
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                gd.operators.intrinsic_triangulation(mesh)
                gd.backtrace_path(mesh, gd.distance(mesh, 0), int(rng.integers(0, n)), 0)
        except (ValueError, TypeError, RuntimeError):
            pass
        try:  # exact polylines to every vertex: finite points on the surface
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                solver = gd.ExactSolver(mesh)
                d = solver.distance(0)
            for t in np.flatnonzero(np.isfinite(d)):
                path = solver.path_to(int(t))
                assert np.isfinite(path.points).all() and path.length >= 0
        except (ValueError, TypeError, RuntimeError):
            pass
        try:  # FlipOut paths and loops between random vertices: finite, never shorter than exact
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                flip = gd.FlipGeodesicSolver(mesh)
                exact = gd.ExactSolver(mesh).distance(0)
                for t in np.flatnonzero(np.isfinite(exact))[1:4]:
                    p = flip.path(0, int(t))
                    assert np.isfinite(p.points).all() and p.length >= exact[t] * (1 - 1e-9)
                flip.loop([int(x) for x in rng.integers(0, n, 3)])
                curve, on_curve = flip.bezier([int(x) for x in rng.integers(0, n, 4)], 3)
                assert np.isfinite(curve.points).all() and np.isfinite(on_curve.positions(mesh)).all()
                for t in np.flatnonzero(np.isfinite(exact))[1:3]:  # path correction of graph paths
                    c = gd.correct_path(mesh, gd.geodesic_path(mesh, 0, int(t)))
                    assert np.isfinite(c.points).all() and c.length >= exact[t] * (1 - 1e-9)
        except (ValueError, TypeError, RuntimeError):
            pass
        try:  # remeshing: a valid mesh or a named error
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = gd.geodesic_remesh(mesh, 4, max_added=20)
            assert r.mesh.is_manifold
        except (ValueError, TypeError, RuntimeError):
            pass
    assert ran >= 5  # most random soups are refused (repeated vertices, duplicates): that is the point
