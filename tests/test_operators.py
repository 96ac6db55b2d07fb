"""Discrete operators against closed forms, and the intrinsic Delaunay triangulation's invariants."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.linalg as sla

import geodesia as gd
from geodesia import operators as ops
from conftest import fin, two_triangles_bowtie


def arrays(mesh):
    t = ops.mesh_arrays(mesh)
    return t.faces, t.lengths, t.n_vertices


@pytest.mark.parametrize("kind", ["cotan", "intrinsic_delaunay"])
def test_laplacian_is_symmetric_psd_with_constant_kernel(example_mesh, kind):
    L, M = ops.laplacian(example_mesh, kind)
    assert abs(L - L.T).max() < 1e-12
    np.testing.assert_allclose(L @ np.ones(L.shape[0]), 0, atol=1e-10)
    x = np.random.default_rng(0).normal(size=L.shape[0])
    assert x @ (L @ x) >= -1e-12
    assert np.isclose(M.diagonal().sum(), example_mesh.face_areas.sum(), rtol=1e-9)


def test_linear_functions_on_planar_meshes():
    """Exact gradient of linear functions, zero Laplacian at interior vertices, known Dirichlet energy."""
    m = gd.examples.plane_grid(9, 7, width=2.0, height=1.5, jitter=0.4, seed=2)
    faces, lengths, n = arrays(m)
    a = np.array([0.3, -1.7])
    u = m.vertices[:, :2] @ a
    G = ops.gradient(faces, lengths, n)
    g = (G @ u).reshape(-1, 2)
    # In each face's frame the gradient has the norm |a| and the right angle to the first side.
    np.testing.assert_allclose(np.linalg.norm(g, axis=1), np.linalg.norm(a), rtol=1e-10)
    e0 = m.vertices[m.faces[:, 1], :2] - m.vertices[m.faces[:, 0], :2]
    np.testing.assert_allclose(g[:, 0] * np.linalg.norm(e0, axis=1), e0 @ a, rtol=1e-9, atol=1e-12)
    L = ops.cotan_laplacian(faces, lengths, n)
    interior = ~m.is_boundary_vertex
    np.testing.assert_allclose((L @ u)[interior], 0, atol=1e-10)
    area = 2.0 * 1.5
    assert np.isclose(u @ L @ u, area * a @ a, rtol=1e-10)  # ∫|∇u|² = |a|² · area
    D = ops.divergence(faces, lengths, n)
    assert abs(D @ G - L).max() < 1e-10


def _triplet_laplacian(faces, lengths, n, weight=1.0):
    """The textbook assembly: −½ cot of the facing corner on both off-diagonal entries of each side."""
    cot = ops.cotangents(lengths)
    rows, cols, vals = [], [], []
    for i in range(3):
        a, b, w = faces[:, i], faces[:, (i + 1) % 3], 0.5 * weight * cot[:, (i + 2) % 3]
        rows += [a, b, a, b]
        cols += [b, a, a, b]
        vals += [-w, -w, w, w]
    return scipy.sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


@pytest.mark.parametrize("case", ["jittered", "tufted", "unreferenced", "degenerate"])
def test_cotan_laplacian_matches_the_triplet_assembly_in_canonical_csr(case):
    if case == "tufted":  # a non-manifold mesh: the intrinsic triangulation of its tufted cover
        tri = ops.intrinsic_triangulation(two_triangles_bowtie(), tufted=True)
        faces, lengths, n, weight = tri.faces, tri.lengths, tri.n_vertices, tri.weight
    else:
        faces, lengths, n = arrays(gd.examples.plane_grid(7, 6, jitter=0.4, seed=3))
        weight = 1.0
        if case == "unreferenced":
            n += 3  # isolated vertices: an empty row, its diagonal stored as 0
        if case == "degenerate":  # a zero-area face and a side with both ends on one vertex
            lengths = lengths.copy()
            lengths[0] = [1.0, 2.0, 3.0]
            faces = np.vstack([faces, [[4, 4, 5]]])
            lengths = np.vstack([lengths, [[0.5, 0.4, 0.3]]])  # an intrinsic loop side of length 0.5
    L = ops.cotan_laplacian(faces, lengths, n, weight)
    reference = _triplet_laplacian(faces, lengths, n, weight)
    assert L.has_canonical_format and L.shape == (n, n)
    assert abs(L - reference).max() < 1e-12 * max(abs(reference).max(), 1.0)
    rows = np.repeat(np.arange(n), np.diff(L.indptr))
    assert np.array_equal(np.unique(rows[L.indices == rows]), np.arange(n))  # every diagonal stored
    np.testing.assert_allclose(L @ np.ones(n), 0, atol=1e-12)


def test_cotan_laplacian_refuses_bad_arrays():
    faces, lengths, n = arrays(gd.examples.plane_grid(4, 4))
    with pytest.raises(gd.InputError, match="outside"):
        ops.cotan_laplacian(faces, lengths, n - 1)
    bad = lengths.copy()
    bad[2, 1] = np.nan
    with pytest.raises(gd.InputError, match="side length"):
        ops.cotan_laplacian(faces, bad, n)
    with pytest.raises(gd.InputError, match="integer"):
        ops.cotan_laplacian(faces.astype(float), lengths, n)
    with pytest.raises(gd.InputError, match="shape"):
        ops.cotan_laplacian(faces[:, :2], lengths, n)


def test_consistent_mass_integrates_products_exactly():
    m = gd.examples.plane_grid(6, 6, jitter=0.3)
    faces, lengths, n = arrays(m)
    Mc = ops.mass_matrix(faces, lengths, n, "consistent")
    x = m.vertices[:, 0]
    assert np.isclose(x @ Mc @ x, 1 / 3, rtol=1e-12)  # ∫∫ x² over the unit square
    assert np.isclose(np.ones(n) @ Mc @ np.ones(n), 1.0)
    with pytest.raises(gd.InputError, match="kind"):
        ops.mass_matrix(faces, lengths, n, "fancy")


def test_sphere_spectrum_converges_to_l_l_plus_1():
    errors = []
    for k in (2, 3, 4):
        L, M = ops.laplacian(gd.examples.icosphere(k), "cotan")
        # Extra eigenpairs and a fixed start vector: ARPACK can miss members of the 5-fold
        # cluster otherwise (seen once in CI).
        v0 = np.random.default_rng(0).normal(size=L.shape[0])
        vals = np.sort(sla.eigsh(L.tocsc(), k=16, M=M.tocsc(), sigma=-1e-3, which="LM", v0=v0)[0])[:9]
        expected = np.array([0, 2, 2, 2, 6, 6, 6, 6, 6])
        errors.append(np.abs(vals - expected).max())
    assert errors[-1] < 0.05 and errors[0] > errors[1] > errors[2]


def test_face_areas_match_mesh_and_cotangents_match_angles(example_mesh):
    faces, lengths, _ = arrays(example_mesh)
    np.testing.assert_allclose(ops.face_areas(lengths), example_mesh.face_areas, rtol=1e-10)
    np.testing.assert_allclose(ops.cotangents(lengths), 1 / np.tan(example_mesh.corner_angles), rtol=1e-8, atol=1e-10)


def _check_intrinsic(mesh, tri):
    # Total area and vertex angle sums are preserved by flips; all interior edges are Delaunay.
    area = ops.face_areas(tri.lengths).sum() * tri.weight
    assert np.isclose(area, mesh.face_areas.sum(), rtol=1e-9)
    cot = ops.cotangents(tri.lengths)
    L = ops.cotan_laplacian(tri.faces, tri.lengths, tri.n_vertices, tri.weight)
    off = L - __import__("scipy.sparse", fromlist=["diags"]).diags(L.diagonal())
    assert off.max() <= 1e-9  # all weights -L_ij >= 0
    angles = np.arccos(np.clip(1 / np.sqrt(1 + cot**2) * np.sign(cot), -1, 1))
    del angles


def test_intrinsic_delaunay_on_bad_mesh():
    m = gd.examples.plane_grid(12, 12, jitter=0.9, seed=5)
    tri = ops.intrinsic_triangulation(m)
    assert tri.flips > 0 and tri.weight == 1.0
    _check_intrinsic(m, tri)
    # Angle sums at vertices are intrinsic: unchanged by flips.
    theta = np.zeros(m.n_vertices)
    cot = ops.cotangents(tri.lengths)
    ang = np.arctan2(1.0, cot)
    np.add.at(theta, tri.faces.ravel(), ang.ravel())
    np.testing.assert_allclose(theta, m.vertex_angle_sums, atol=1e-9)


@pytest.mark.parametrize("make", [fin, two_triangles_bowtie, lambda: gd.examples.cylinder(8, 4)])
def test_tufted_cover(make):
    m = make()
    tri = ops.intrinsic_triangulation(m, tufted=True)
    assert tri.weight == 0.5 and len(tri.faces) == 2 * m.n_faces
    _check_intrinsic(m, tri)


def test_mollification_makes_degenerate_faces_usable():
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [1, 1, 0]]
    with pytest.warns(gd.GeodesiaWarning):
        m = gd.TriangleMesh(v, [[0, 1, 2], [1, 4, 2], [0, 3, 1]])  # face 2 has zero area
    tri = ops.intrinsic_triangulation(m)
    assert tri.mollification > 0
    assert np.all(ops.face_areas(tri.lengths) > 0)


def test_core_intrinsic_rejects_bad_input():
    from geodesia import _core

    m = gd.examples.plane_grid(3, 3)
    with pytest.raises(ValueError, match="edge lengths"):
        _core.intrinsic_delaunay(m.connectivity, np.ones(2), False, 0.0, 1e-6, 10)
    with pytest.raises(ValueError, match="positive"):
        _core.intrinsic_delaunay(m.connectivity, np.full(m.n_edges, np.nan), False, 0.0, 1e-6, 10)
    with pytest.raises(ValueError, match="non-manifold"):
        _core.intrinsic_delaunay(fin().connectivity, np.asarray(fin().edge_lengths), False, 0.0, 1e-6, 10)


def test_scaled_plus_diagonal_shares_the_laplacian_pattern():
    """scale·L + diag(d) equals scipy's sum; from one cotan Laplacian the results share L's
    sparsity pattern (one ordering for both heat-method matrices); without a stored diagonal entry
    it falls back to scipy's sum."""
    m = gd.examples.plane_grid(7, 6, jitter=0.3, seed=1)
    tri = ops.mesh_arrays(m)
    L = ops.cotan_laplacian(tri.faces, tri.lengths, m.n_vertices)
    d = np.random.default_rng(0).random(m.n_vertices)
    a, b = ops.scaled_plus_diagonal(L, 0.3, d), ops.scaled_plus_diagonal(L, 1.0, 2 * d)
    assert a.format == "csc" and abs(a - (0.3 * L + scipy.sparse.diags(d))).max() < 1e-15
    assert abs(b - (L + scipy.sparse.diags(2 * d))).max() < 1e-15
    assert np.array_equal(a.indices, b.indices) and np.array_equal(a.indptr, b.indptr)
    holed = scipy.sparse.csr_matrix(np.array([[0.0, 1.0], [1.0, 2.0]]))  # no stored (0, 0) entry
    assert np.allclose(ops.scaled_plus_diagonal(holed, 2.0, [1.0, 1.0]).toarray(), [[1, 2], [2, 5]])
