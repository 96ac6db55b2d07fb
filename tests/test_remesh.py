"""Geodesic Delaunay remeshing: valid manifold output with the input's topology, vertices on the
surface, Delaunay on flat domains, density adaptation, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd
from geodesia import examples as ex


def _check_valid(result, source, n):
    out = result.mesh
    assert out.is_manifold and out.is_consistently_oriented and not len(out.degenerate_faces)
    assert out.euler_characteristic == source.euler_characteristic
    assert len(out.boundary_loops) == len(source.boundary_loops)
    assert out.n_vertices == len(result.samples) >= n
    np.testing.assert_array_equal(out.vertices, source.vertices[result.samples])  # on the surface
    np.testing.assert_array_equal(result.labels[result.samples], np.arange(len(result.samples)))


@pytest.mark.parametrize("make,n", [(lambda: ex.icosphere(4), 150), (lambda: ex.torus(64, 32), 250),
                                    (lambda: ex.cylinder(48, 17), 120), (lambda: ex.plane_with_hole(26), 100)])
def test_output_is_a_valid_surface_like_the_input(make, n):
    mesh = make()
    result = gd.geodesic_remesh(mesh, n)
    _check_valid(result, mesh, n)
    if len(mesh.boundary_loops):  # boundary kept: output boundary vertices are input boundary vertices
        out_boundary = np.concatenate(result.mesh.boundary_loops)
        assert np.all(np.asarray(mesh.is_boundary_vertex)[result.samples[out_boundary]])


def test_flat_square_gives_the_delaunay_triangulation():
    scipy_spatial = pytest.importorskip("scipy.spatial")
    mesh = ex.plane_grid(61, 61, jitter=0.2, seed=2)
    result = gd.geodesic_remesh(mesh, 120)
    _check_valid(result, mesh, 120)
    pts = result.mesh.vertices[:, :2]
    ours = {tuple(sorted(f)) for f in result.mesh.faces.tolist()}
    theirs = {tuple(sorted(f)) for f in scipy_spatial.Delaunay(pts).simplices.tolist()}
    assert len(ours & theirs) >= 0.99 * len(ours)  # ties between cocircular points aside
    raw = gd.geodesic_remesh(mesh, 120, delaunay_flips=False)  # the plain dual: Delaunay up to labels
    _check_valid(raw, mesh, 120)
    raw_faces = {tuple(sorted(f)) for f in raw.mesh.faces.tolist()}
    assert len(raw_faces & theirs) >= 0.8 * len(raw_faces)


def test_density_puts_more_vertices_where_it_is_large():
    mesh = ex.plane_grid(61, 61)
    w = np.where(mesh.vertices[:, 0] < 0.5, 3.0, 1.0)
    result = gd.geodesic_remesh(mesh, 150, density=w)
    _check_valid(result, mesh, 150)
    left = np.mean(result.mesh.vertices[:, 0] < 0.5)
    assert left > 0.75  # cells 3x smaller in length: ~9x more per area on the left


def test_curvature_density_refines_a_bump():
    grid = ex.plane_grid(61, 61)
    v = grid.vertices.copy()
    r2 = ((v[:, :2] - 0.5) ** 2).sum(1)
    v[:, 2] = 0.15 * np.exp(-r2 / 0.01)
    bump = gd.TriangleMesh(v, grid.faces)
    uniform = gd.geodesic_remesh(bump, 120)
    adapted = gd.geodesic_remesh(bump, 120, density="curvature")
    near = lambda r: np.mean((((r.mesh.vertices[:, :2] - 0.5) ** 2).sum(1)) < 0.04)  # noqa: E731
    assert near(adapted) > near(uniform)


def test_real_mesh_with_boundaries():
    from conftest import shared_mesh_path

    mesh = gd.load(shared_mesh_path("stanford-bunny.obj"))  # five boundary loops
    result = gd.geodesic_remesh(mesh, 1500)
    _check_valid(result, mesh, 1500)
    assert np.degrees(result.mesh.corner_angles.min(axis=1)).mean() > 35  # well-shaped triangles


def test_bad_input():
    mesh = ex.icosphere(2)
    with pytest.raises(gd.InputError, match="n must be"):
        gd.geodesic_remesh(mesh, 3)
    with pytest.raises(gd.InputError, match="exceeds"):
        gd.geodesic_remesh(mesh, 10**6)
    with pytest.raises(gd.InputError, match="density"):
        gd.geodesic_remesh(mesh, 20, density=np.zeros(mesh.n_vertices))
    book = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with pytest.raises(gd.MeshError, match="manifold"):
        gd.geodesic_remesh(book, 4)
    with pytest.raises(gd.SolverError):
        gd.geodesic_remesh(ex.torus(64, 32), 4, max_added=0)  # 4 samples cannot triangulate a torus


def _max_opposite_angle_sum(vertices2d, faces):
    """The largest α + β over interior edges of a planar triangulation."""
    m = gd.TriangleMesh(np.column_stack([vertices2d, np.zeros(len(vertices2d))]), faces)
    sums = {}
    for f, angles in zip(range(m.n_faces), m.corner_angles):
        for i in range(3):
            sums.setdefault(int(m.face_edges[f, i]), []).append(angles[(i + 2) % 3])
    return max(sum(v) for v in sums.values() if len(v) == 2)


def test_grid_mesh_isotropic_covers_the_square():
    r = gd.grid.geodesic_mesh((81, 81), 80, spacing=1 / 80)
    out = r.mesh
    assert out.is_manifold and out.euler_characteristic == 1 and len(out.boundary_loops) == 1
    assert out.face_areas.sum() == pytest.approx(1.0, rel=1e-9)  # the corners are samples
    assert _max_opposite_angle_sum(out.vertices[:, :2], out.faces) <= np.pi + 1e-9


def test_grid_mesh_anisotropic_metric_stretches_triangles():
    H = np.diag([1.0, 9.0])  # lengths along y count 3x: cells are 3x shorter in y
    r = gd.grid.geodesic_mesh((81, 81), 80, spacing=1 / 80, metric=H)
    out = r.mesh
    assert out.is_manifold and out.euler_characteristic == 1
    e = out.vertices[out.edges[:, 1]] - out.vertices[out.edges[:, 0]]
    assert 2.0 < np.abs(e[:, 0]).mean() / np.abs(e[:, 1]).mean() < 4.0
    # Delaunay in the metric: map by H^(1/2) and check the empty-circle angle condition.
    mapped = out.vertices[:, :2] * np.array([1.0, 3.0])
    assert _max_opposite_angle_sum(mapped, out.faces) <= np.pi + 0.35


def test_grid_mesh_cost_refines_where_it_is_high():
    x = np.linspace(0, 1, 81)[:, None] * np.ones((1, 81))
    r = gd.grid.geodesic_mesh((81, 81), 80, spacing=1 / 80, cost=1 + 4 * x)
    assert np.mean(r.mesh.vertices[:, 0] > 0.5) > 0.65
    with pytest.raises(gd.InputError, match="shape"):
        gd.grid.geodesic_mesh((10, 10, 10), 20)
    with pytest.raises(gd.InputError, match="n must"):
        gd.grid.geodesic_mesh((10, 10), 2)
