"""Connectivity and geometry of TriangleMesh on meshes with known counts and closed forms."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd
from conftest import fin, two_components, two_triangles_bowtie


def test_tetrahedron_counts():
    m = gd.examples.tetrahedron()
    assert (m.n_vertices, m.n_edges, m.n_faces) == (4, 6, 4)
    assert m.is_closed and m.is_manifold and m.is_consistently_oriented
    assert m.euler_characteristic == 2 and m.genus == 0 and m.n_components == 1
    assert np.allclose(m.edge_lengths, 1.0)
    assert np.allclose(m.face_areas, np.sqrt(3) / 4)
    assert np.allclose(m.corner_angles, np.pi / 3)
    assert np.allclose(m.angle_defects, np.pi)  # 2π - 3·π/3


@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_icosphere_counts(k):
    m = gd.examples.icosphere(k)
    f = 20 * 4**k
    assert (m.n_faces, m.n_edges, m.n_vertices) == (f, 3 * f // 2, f // 2 + 2)
    assert m.is_closed and m.is_manifold and m.genus == 0
    assert np.allclose(np.linalg.norm(m.vertices, axis=1), 1.0)


def test_torus_genus_one():
    m = gd.examples.torus(16, 8)
    assert m.is_closed and m.is_manifold and m.is_consistently_oriented
    assert m.euler_characteristic == 0 and m.genus == 1


def test_cylinder_two_boundary_loops():
    n, rings = 10, 4
    m = gd.examples.cylinder(n, rings)
    assert not m.is_closed and len(m.boundary_loops) == 2
    assert sorted(len(loop) for loop in m.boundary_loops) == [n, n]
    assert len(m.boundary_edges) == 2 * n
    assert m.genus == 0 and m.euler_characteristic == 0
    # Each loop is a walk: consecutive vertices are joined by boundary edges.
    boundary = {tuple(e) for e in m.edges[m.boundary_edges].tolist()}
    for loop in m.boundary_loops:
        for a, b in zip(loop, np.roll(loop, -1)):
            assert (min(a, b), max(a, b)) in boundary


def test_two_components():
    m = two_components()
    assert m.n_components == 2
    assert [len(c) for c in m.components] == [4, 4]
    assert set(m.vertex_components[:4]) == {0} and set(m.vertex_components[4:]) == {1}
    assert m.genus == 0 and m.euler_characteristic == 4


def test_bowtie_nonmanifold_vertex():
    m = two_triangles_bowtie()
    assert m.is_edge_manifold and not m.is_vertex_manifold
    assert m.nonmanifold_vertices.tolist() == [0]
    assert m.genus is None
    with pytest.raises(gd.MeshError, match="vertex 0"):
        m.require_manifold("test")


def test_fin_nonmanifold_edge():
    m = fin()
    assert not m.is_edge_manifold
    e = int(m.nonmanifold_edges[0])
    assert m.edges[e].tolist() == [0, 1] and m.edge_face_counts[e] == 3
    assert set(m.nonmanifold_vertices.tolist()) == {0, 1}
    with pytest.raises(gd.MeshError, match=r"edge \d+ \(0, 1\) has 3 faces"):
        m.require_manifold("test")


def test_inconsistent_orientation_detected():
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    ok = gd.TriangleMesh(v, [[0, 1, 2], [1, 3, 2]])
    bad = gd.TriangleMesh(v, [[0, 1, 2], [1, 2, 3]])
    assert ok.is_consistently_oriented
    assert not bad.is_consistently_oriented
    assert bad.edges[bad.inconsistent_edges].tolist() == [[1, 2]]


def test_unreferenced_vertices_allowed():
    m = gd.TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], [[0, 1, 2]])
    assert m.unreferenced_vertices.tolist() == [3]
    assert m.vertex_components[3] == -1 and m.n_components == 1
    assert m.euler_characteristic == 1
    assert np.allclose(m.bounding_box, [[0, 0, 0], [1, 1, 0]])


def test_edge_and_face_incidence_are_consistent(example_mesh):
    m = example_mesh
    fe = m.face_edges
    for i in range(3):
        a, b = m.faces[:, i], m.faces[:, (i + 1) % 3]
        assert np.array_equal(m.edges[fe[:, i]], np.sort(np.stack([a, b], 1), axis=1))
    # Each face appears in edge_faces of its three edges.
    for f in range(0, m.n_faces, 7):
        for e in fe[f]:
            assert f in m.edge_faces[e]
    assert np.array_equal(m.adjacency_matrix.toarray() > 0, (m.adjacency_matrix.toarray() > 0).T)


def test_gauss_bonnet(example_mesh):
    m = example_mesh
    assert np.isclose(m.angle_defects.sum(), 2 * np.pi * m.euler_characteristic, atol=1e-9)


def test_triangle_angles_sum_to_pi(example_mesh):
    assert np.allclose(example_mesh.corner_angles.sum(axis=1), np.pi)


def test_vertex_types_on_developable_and_curved_meshes():
    plane = gd.examples.plane_grid(5, 5, jitter=0.3)
    corners = [0, 4, 20, 24]  # boundary corners turn by π/2: convex, i.e. spherical
    types = plane.vertex_types()
    assert np.all(types[corners] == gd.VertexType.SPHERICAL)
    assert np.all(np.delete(types, corners) == gd.VertexType.EUCLIDEAN)
    cyl = gd.examples.cylinder(8, 3)
    assert np.all(cyl.vertex_types() == gd.VertexType.EUCLIDEAN)  # the prism is intrinsically flat
    sphere = gd.examples.icosphere(1)
    assert np.all(sphere.vertex_types() == gd.VertexType.SPHERICAL)
    cone = gd.examples.cone(8, 2)
    types = cone.vertex_types()
    assert types[0] == gd.VertexType.SPHERICAL  # the apex
    assert np.all(types[1:9] == gd.VertexType.EUCLIDEAN)  # the inner ring unrolls flat
    assert np.all(types[9:] == gd.VertexType.SPHERICAL)  # the base is a convex polygon when unrolled
    # A saddle: raise alternate neighbours of a centre vertex.
    ring = np.linspace(0, 2 * np.pi, 7)[:-1]
    v = np.vstack([[0, 0, 0], np.stack([np.cos(ring), np.sin(ring), 0.5 * (-1) ** np.arange(6)], 1)])
    f = [[0, 1 + i, 1 + (i + 1) % 6] for i in range(6)]
    saddle = gd.TriangleMesh(v, f)
    assert saddle.vertex_types()[0] == gd.VertexType.HYPERBOLIC


def test_face_normals_and_vertex_normals_of_sphere():
    m = gd.examples.icosphere(3)
    centroids = m.vertices[m.faces].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", m.face_normals, centroids) > 0)  # outward orientation
    assert np.allclose(np.linalg.norm(m.face_normals, axis=1), 1)
    assert np.allclose(m.vertex_normals, m.vertices, atol=0.02)
    assert np.isclose(m.face_areas.sum(), 4 * np.pi, rtol=0.01)


def test_arrays_are_read_only():
    m = gd.examples.plane_grid(3, 3)
    for a in (m.vertices, m.faces, m.edges, m.edge_lengths, m.face_areas, m.edge_faces):
        with pytest.raises(ValueError):
            a[0] = 0


def test_planar_input_is_embedded():
    m = gd.TriangleMesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]])
    assert m.vertices.shape == (3, 3) and np.all(m.vertices[:, 2] == 0)


def test_degenerate_faces_warn_and_are_reported():
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]
    with pytest.warns(gd.GeodesiaWarning, match="zero-area"):
        m = gd.TriangleMesh(v, [[0, 1, 2], [0, 1, 3]])
    assert m.degenerate_faces.tolist() == [1]
    with pytest.raises(gd.MeshError, match="face 1"):
        m.require_nondegenerate("test")


def test_from_any():
    tri = gd.examples.tetrahedron()
    m = gd.TriangleMesh.from_any((tri.vertices, tri.faces))
    assert m.n_faces == 4

    class TrimeshLike:
        vertices, faces = tri.vertices, tri.faces

    assert gd.TriangleMesh.from_any(TrimeshLike()).n_edges == 6
    meshio = pytest.importorskip("meshio")
    assert gd.TriangleMesh.from_any(meshio.Mesh(tri.vertices, [("triangle", tri.faces)])).n_faces == 4
    with pytest.raises(gd.MeshError, match="cannot read a mesh"):
        gd.TriangleMesh.from_any(42)


def test_connectivity_scales(benchmark=None):
    """A 1.3M-face mesh builds in a few seconds (the foundation's 'about a second' on a fast core)."""
    import time

    m0 = gd.examples.icosphere(6)  # 81,920 faces, then scale by tiling copies
    v = np.vstack([m0.vertices + [3 * i, 0, 0] for i in range(16)])
    f = np.vstack([m0.faces + i * m0.n_vertices for i in range(16)])
    t0 = time.perf_counter()
    m = gd.TriangleMesh(v, f)
    seconds = time.perf_counter() - t0
    assert m.n_faces == 16 * 81920 and m.n_components == 16
    assert seconds < 15
