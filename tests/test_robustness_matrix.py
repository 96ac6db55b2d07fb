"""Every registered method on every real mesh of ../shared/meshes (skipped when absent), from a
vertex and from a face point: finite on the source's component, inf elsewhere, never NaN, or a
named `GeodesiaError` where the method needs a manifold; within a stated time. The method lists
are the registries (`geodesia.distance.SOLVERS`, `geodesia.paths.PATH_METHODS`): a new method is
covered by registering it. The matrix is printed at the end of the test run."""

from __future__ import annotations

import time
import warnings

import numpy as np
import pytest

import geodesia as gd
from conftest import MESHES, ROBUSTNESS, largest_component_source
from geodesia.distance import SOLVERS
from geodesia.paths import PATH_METHODS

MESH_NAMES = ["spot.obj", "truck.obj", "fertility.off", "fandisk.obj", "face.obj", "stanford-bunny.obj",
              "armadillo.obj", "nefertiti.obj", "ogre.obj", "macaque_147k.ply"]
# Seconds allowed per (method, mesh) on the 2-core reference machine, both queries together; about
# 3x the measured worst (regularized and exact on the 147k-vertex macaque).
TIME_LIMIT = {"graph": 5, "fast_marching": 5, "virtual_source": 5, "heat": 20, "exact": 40, "regularized": 90,
              "flip": 40, "correction": 10, "exact(epsilon=1e-3)": 40}
# Solver variants run like the registered methods: name -> (method, constructor options).
VARIANTS = {"exact(epsilon=1e-3)": ("exact", {"epsilon": 1e-3})}
_meshes: dict = {}


def _mesh(name):
    path = MESHES / name
    if not path.is_file():
        pytest.skip(f"{path} not available")
    if name not in _meshes:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gd.GeodesiaWarning)
            _meshes[name] = gd.load(path)
    return _meshes[name]


def _sources(mesh):
    """The first referenced vertex, a face point beside it, and the lowest vertex of the largest
    component (PEERS.md's source; on meshes like ogre another component, where a bow-tie vertex
    once left virtual sources short of three vertices)."""
    comp = np.asarray(mesh.vertex_components)
    v = int(np.flatnonzero(comp >= 0)[0])
    f = int(mesh.vertex_faces(v)[0])
    return comp, v, gd.SurfacePoint(f, [0.2, 0.3, 0.5]), largest_component_source(mesh)


@pytest.mark.parametrize("name", MESH_NAMES)
@pytest.mark.parametrize("method", sorted(SOLVERS) + sorted(VARIANTS))
def test_distance_method_on_real_mesh(method, name):
    mesh = _mesh(name)
    comp, v, fp, largest = _sources(mesh)
    base, options = VARIANTS.get(method, (method, {}))
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gd.GeodesiaWarning)
            solver = SOLVERS[base](mesh, **options)
            fields = [solver.distance(v), solver.distance(fp)] + ([solver.distance(largest)] if largest != v else [])
    except gd.GeodesiaError as exc:
        ROBUSTNESS[(method, name)] = type(exc).__name__
        assert isinstance(exc, ValueError) and not mesh.is_manifold  # only non-manifold meshes are refused
        return
    seconds = time.perf_counter() - t0
    ROBUSTNESS[(method, name)] = f"ok {seconds:.1f}s"
    for d, s in zip(fields, [v, v, largest]):
        same = comp == comp[s]
        assert not np.isnan(d).any()
        assert np.all(np.isfinite(d[same])), f"{method} on {name}: inf on the source's component"
        assert np.all(np.isinf(d[~same])), f"{method} on {name}: finite off the source's component"
    assert seconds < TIME_LIMIT[method], f"{method} on {name} took {seconds:.1f} s"
    if "epsilon" in options:  # within its bound of the exact distances
        exact = SOLVERS[base](mesh).distance(v)
        ok = (comp == comp[v]) & (exact > 0)
        assert np.max(np.abs(fields[0][ok] - exact[ok]) / exact[ok]) <= options["epsilon"]


@pytest.mark.parametrize("name", MESH_NAMES)
@pytest.mark.parametrize("method", sorted(PATH_METHODS))
def test_path_method_on_real_mesh(method, name):
    mesh = _mesh(name)
    comp, v, _, _ = _sources(mesh)
    d = gd.distance(mesh, v)  # graph distance picks the farthest vertex of the component
    target = int(np.argmax(np.where(np.isfinite(d), d, -1)))
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gd.GeodesiaWarning)
            path = gd.geodesic_path(mesh, v, target, method=method)
    except gd.GeodesiaError as exc:
        ROBUSTNESS[(f"path:{method}", name)] = type(exc).__name__
        assert isinstance(exc, ValueError) and not (mesh.is_manifold and mesh.is_consistently_oriented)
        return
    seconds = time.perf_counter() - t0
    ROBUSTNESS[(f"path:{method}", name)] = f"ok {seconds:.1f}s"
    assert np.isfinite(path.points).all() and np.isfinite(path.length)
    np.testing.assert_allclose(path.points[0], mesh.vertices[v], atol=1e-9 * mesh.diagonal)
    np.testing.assert_allclose(path.points[-1], mesh.vertices[target], atol=1e-9 * mesh.diagonal)
    assert path.length <= d[target] * (1 + 1e-9)  # never longer than the edge path
    assert seconds < TIME_LIMIT.get(method, 10), f"{method} path on {name} took {seconds:.1f} s"
