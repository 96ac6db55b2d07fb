"""The locality order the front solvers run in: a renumbering invisible to users."""

import numpy as np
import pytest

import geodesia as gd
from geodesia._locality import LocalOrder, far_edge_share, morton_keys
from geodesia.distance import exact as exact_module


def shuffled(mesh, seed=0):
    """The same surface with vertices and faces in random order (and each face's corners rotated)."""
    rng = np.random.default_rng(seed)
    vperm = rng.permutation(mesh.n_vertices)  # new -> old
    new_of = np.empty_like(vperm)
    new_of[vperm] = np.arange(len(vperm))
    faces = new_of[np.asarray(mesh.faces)][rng.permutation(mesh.n_faces)]
    faces = np.array([np.roll(f, k) for f, k in zip(faces, rng.integers(0, 3, len(faces)))])
    return gd.TriangleMesh(np.asarray(mesh.vertices)[vperm], faces), new_of


def adjacent_face_gaps(mesh):
    c = mesh.edge_faces  # (E, 2), -1 on the boundary
    both = (c >= 0).all(axis=1)
    return np.abs(c[both, 0] - c[both, 1])


def test_order_is_a_renumbering_keeping_corner_order():
    mesh, _ = shuffled(gd.examples.icosphere(4))
    order = LocalOrder(mesh)
    assert not order.identity
    assert sorted(order.vertex_user) == list(range(mesh.n_vertices))
    assert np.array_equal(order.vertex_inner[order.vertex_user], np.arange(mesh.n_vertices))
    assert np.array_equal(order.face_inner[order.face_user], np.arange(mesh.n_faces))
    # Face f is inner face face_inner[f] with the same corners in the same order.
    assert np.array_equal(order.inner.faces[order.face_inner], order.vertex_inner[mesh.faces])
    assert np.array_equal(order.inner.vertices, mesh.vertices[order.vertex_user])


def test_order_brings_neighbours_together():
    mesh, _ = shuffled(gd.examples.icosphere(4))
    inner = LocalOrder(mesh).inner
    # Random order: adjacent faces ~n/3 apart; along the curve most are near each other.
    assert np.median(adjacent_face_gaps(mesh)) > mesh.n_faces / 5
    assert np.median(adjacent_face_gaps(inner)) < mesh.n_faces / 100
    assert far_edge_share(mesh.edges) > 0.5 and far_edge_share(inner.edges) < 0.1
    # The renumbered copy is a valid mesh of the same surface.
    assert inner.n_edges == mesh.n_edges and inner.is_manifold and inner.is_consistently_oriented
    np.testing.assert_allclose(np.sort(inner.edge_lengths), np.sort(mesh.edge_lengths))


def test_a_local_mesh_is_kept_as_it_is():
    mesh = gd.examples.plane_grid(70, 70)  # row by row: every edge within one row of indices
    order = LocalOrder(mesh)
    assert order.identity and order.inner is mesh
    assert [len(a) for a in order.core_orders] == [0, 0]
    d = np.arange(mesh.n_vertices, dtype=float)
    assert order.field(d) is d


def test_morton_keys_follow_the_z_curve():
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float)
    assert morton_keys(pts, bits=1).tolist() == [0, 1, 2, 4, 7]
    assert morton_keys(np.zeros((3, 3))).tolist() == [0, 0, 0]  # a point cloud of one point


def test_exact_answers_in_user_numbering():
    base = gd.examples.icosphere(5)
    mesh, new_of = shuffled(base, seed=1)
    assert not mesh._local_order.identity
    assert mesh.n_faces >= exact_module._LOCAL_ORDER_FROM  # the exact solver renumbers from there
    d_base = gd.ExactSolver(base).distance(5)
    solver = gd.ExactSolver(mesh)
    r = solver.propagate([int(new_of[5]), int(new_of[77])])
    both = np.minimum(d_base, gd.ExactSolver(base).distance(77))
    np.testing.assert_allclose(r.distance[new_of], both, rtol=0, atol=1e-12)
    assert set(np.unique(r.nearest_source)) == {0, 1}
    d = solver.distance(int(new_of[5]))
    np.testing.assert_allclose(d[new_of], d_base, rtol=0, atol=1e-12)
    # Paths come back as points of the user's faces.
    path = solver.path_to(int(new_of[300]))
    on_faces = gd.SurfacePoints(path.surface_points.faces, path.surface_points.barycentric).positions(mesh)
    np.testing.assert_allclose(on_faces, path.points, atol=1e-12)
    assert path.length == pytest.approx(d_base[300], rel=1e-12)
    # A face point: distance_at and a path to it, in the user's face numbering.
    target = gd.SurfacePoint(17, [0.2, 0.3, 0.5])
    value = solver.distance_at(gd.SurfacePoints([17], [[0.2, 0.3, 0.5]]))[0]
    to_point = solver.path_to(target)
    assert to_point.length == pytest.approx(value, rel=1e-9)
    np.testing.assert_allclose(to_point.points[-1], target.position(mesh), atol=1e-12)
    # Targets are user vertices too.
    t = int(new_of[200])
    assert solver.distance(int(new_of[5]), targets=[t])[t] == pytest.approx(d_base[200], rel=1e-12)


def test_core_checks_the_orders():
    mesh = gd.examples.icosphere(1)
    conn, lengths = mesh.connectivity, np.ascontiguousarray(mesh.edge_lengths)
    nv, nf = mesh.n_vertices, mesh.n_faces
    ident_v, ident_f = np.arange(nv, dtype=np.int32), np.arange(nf, dtype=np.int32)
    from geodesia import _core

    _core.ExactGeodesicMesh(conn, lengths, ident_v, ident_f)  # fine
    bad_v = ident_v.copy()
    bad_v[3] = bad_v[4]
    with pytest.raises(ValueError, match="vertex order is not a permutation"):
        _core.ExactGeodesicMesh(conn, lengths, bad_v, ident_f)
    bad_f = ident_f.copy()
    bad_f[0] = nf
    with pytest.raises(ValueError, match="face order is not a permutation"):
        _core.ExactGeodesicMesh(conn, lengths, ident_v, bad_f)
    with pytest.raises(ValueError, match="one entry per vertex and face"):
        _core.ExactGeodesicMesh(conn, lengths, ident_v[:-1], ident_f)
    with pytest.raises(ValueError, match="one entry per vertex and face"):
        _core.ExactGeodesicMesh(conn, lengths, ident_v, np.zeros(0, np.int32))


@pytest.mark.parametrize("method", ["graph", "fast_marching", "virtual_source"])
def test_front_solvers_answer_in_user_numbering(method):
    base = gd.examples.icosphere(4)
    mesh, new_of = shuffled(base, seed=2)
    assert not mesh._local_order.identity
    lengths_base = base.edge_lengths * (1 + 0.5 * np.sin(np.arange(base.n_edges)))  # another metric
    # The same metric on the shuffled mesh's edges (matched by their user vertex pairs).
    key = lambda m, pairs: pairs[:, 0].astype(np.int64) * m.n_vertices + pairs[:, 1]  # noqa: E731
    moved = np.sort(new_of[base.edges], axis=1)
    lengths = np.empty(mesh.n_edges)
    lengths[np.searchsorted(key(mesh, mesh.edges), key(mesh, moved))] = lengths_base
    solver_cls = {"graph": gd.GraphSolver, "fast_marching": gd.FastMarchingSolver,
                  "virtual_source": gd.VirtualSourceSolver}[method]
    for kw_base, kw in (({}, {}), ({"edge_lengths": lengths_base}, {"edge_lengths": lengths})):
        a = solver_cls(base, **kw_base).propagate([5, 300])
        b = solver_cls(mesh, **kw).propagate([int(new_of[5]), int(new_of[300])])
        # Virtual sources depend on the order fronts meet in (ties): close, not identical.
        rtol = 1e-2 if method == "virtual_source" else 1e-9
        np.testing.assert_allclose(b.distance[new_of], a.distance, rtol=rtol, atol=1e-12)
        agree = np.mean(b.nearest_source[new_of] == a.nearest_source)
        assert agree > 0.99  # ties between the two sources may split either way
        # Exactly the solver run on the renumbered mesh, mapped back.
        order = mesh._local_order
        inner_kw = {"edge_lengths": order.edge_values(lengths)} if kw else {}
        c = solver_cls(order.inner, **inner_kw).propagate(order.vertex_inner[[new_of[5], new_of[300]]].tolist())
        np.testing.assert_allclose(order.field(np.asarray(c.distance))[...], b.distance, rtol=1e-12)
    if method == "graph":  # the tree comes back in user numbering: each step is an edge of its length
        r = gd.GraphSolver(mesh).propagate(int(new_of[5]))
        v = np.flatnonzero(r.predecessor >= 0)
        p = r.predecessor[v]
        step = np.linalg.norm(mesh.vertices[v] - mesh.vertices[p], axis=1)
        np.testing.assert_allclose(r.distance[v], r.distance[p] + step, rtol=1e-12)
        expected = gd.GraphSolver(base).distance(5)[300]
        assert gd.GraphSolver(mesh).path(int(new_of[5]), int(new_of[300])).length == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("method", ["graph", "fast_marching", "virtual_source"])
def test_an_edge_length_metric_seeds_face_points_in_that_metric(method):
    # Every length doubled is the same surface twice as large: every distance doubles, also from
    # and to points inside faces (their in-face distances come from the metric, not the embedding).
    mesh, _ = shuffled(gd.examples.icosphere(4), seed=3)
    solver_cls = {"graph": gd.GraphSolver, "fast_marching": gd.FastMarchingSolver,
                  "virtual_source": gd.VirtualSourceSolver}[method]
    one, two = solver_cls(mesh), solver_cls(mesh, edge_lengths=2 * mesh.edge_lengths)
    sources = [7, gd.SurfacePoint(40, [0.2, 0.3, 0.5])]
    np.testing.assert_allclose(two.distance(sources), 2 * one.distance(sources), rtol=1e-12)
    if method != "virtual_source":
        target = gd.SurfacePoint(900, [0.6, 0.3, 0.1])
        assert two.distance_between(7, target) == pytest.approx(2 * one.distance_between(7, target), rel=1e-12)


def test_corner_sq_distances_match_the_embedding():
    from geodesia.distance._front import corner_sq_distances

    mesh = gd.examples.icosphere(2)
    rng = np.random.default_rng(4)
    faces = rng.integers(0, mesh.n_faces, 50)
    bary = rng.dirichlet([1, 1, 1], 50)
    points = np.einsum("kc,kcd->kd", bary, mesh.vertices[mesh.faces[faces]])
    expected = np.sum((mesh.vertices[mesh.faces[faces]] - points[:, None]) ** 2, axis=2)
    np.testing.assert_allclose(corner_sq_distances(mesh, mesh.edge_lengths, faces, bary), expected, atol=1e-14)


def test_graph_paths_measure_their_ends_in_the_metric():
    mesh = gd.examples.icosphere(3)
    one, two = gd.GraphSolver(mesh), gd.GraphSolver(mesh, edge_lengths=2 * mesh.edge_lengths)
    a, b = gd.SurfacePoint(3, [0.2, 0.3, 0.5]), gd.SurfacePoint(500, [0.6, 0.3, 0.1])
    assert two.path(a, b).length == pytest.approx(2 * one.path(a, b).length, rel=1e-12)
    same = gd.SurfacePoint(3, [0.5, 0.4, 0.1])  # the straight segment inside one face
    direct = one.path(a, same)
    assert direct.length == pytest.approx(np.linalg.norm(direct.points[-1] - direct.points[0]), rel=1e-12)
    assert two.path(a, same).length == pytest.approx(2 * direct.length, rel=1e-12)
