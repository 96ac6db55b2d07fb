"""Mesh and field I/O: round trips, polygons, fields readable by other tools, clear errors."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd


@pytest.fixture
def mesh():
    return gd.examples.torus(10, 6)


@pytest.mark.parametrize("ext", [".obj", ".off", ".ply", ".vtk", ".stl"])
def test_round_trip(tmp_path, mesh, ext):
    path = tmp_path / f"m{ext}"
    gd.save(path, mesh)
    back = gd.load(path) if ext != ".vtk" else None
    if ext == ".vtk":
        meshio = pytest.importorskip("meshio")
        back = gd.TriangleMesh.from_any(meshio.read(path))
    assert back.n_faces == mesh.n_faces
    if ext == ".stl":  # STL merges corners by position: same vertex set, possibly reordered
        assert back.n_vertices == mesh.n_vertices and back.genus == 1
        np.testing.assert_allclose(np.sort(back.vertices, axis=0), np.sort(mesh.vertices, axis=0), atol=1e-6)
    else:
        np.testing.assert_allclose(back.vertices, mesh.vertices, rtol=1e-15)
        np.testing.assert_array_equal(back.faces, mesh.faces)


def test_ply_and_vtk_fields_are_readable_by_meshio(tmp_path, mesh):
    meshio = pytest.importorskip("meshio")
    d = gd.distance(mesh, 0)
    for ext in (".ply", ".vtk"):
        path = tmp_path / f"f{ext}"
        gd.save(path, mesh, vertex_data={"distance": d})
        m = meshio.read(path)
        np.testing.assert_allclose(np.ravel(m.point_data["distance"]), d)


def test_fields_as_npy_and_text(tmp_path, mesh):
    d = gd.distance(mesh, 0)
    gd.save_field(tmp_path / "d.npy", d)
    gd.save_field(tmp_path / "d.txt", d)
    np.testing.assert_array_equal(np.load(tmp_path / "d.npy"), d)
    np.testing.assert_allclose(np.loadtxt(tmp_path / "d.txt"), d, rtol=1e-15)
    with pytest.raises(gd.InputError, match="unknown field format"):
        gd.save_field(tmp_path / "d.xyz", d)


def test_polygons_are_triangulated(tmp_path):
    (tmp_path / "quad.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\n")
    m = gd.load(tmp_path / "quad.obj")
    assert m.n_faces == 2 and np.isclose(m.face_areas.sum(), 1.0)
    (tmp_path / "quad.off").write_text("OFF\n# comment\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
    assert gd.load(tmp_path / "quad.off").n_faces == 2
    (tmp_path / "neg.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n")
    assert gd.load(tmp_path / "neg.obj").faces.tolist() == [[0, 1, 2]]


def test_ascii_ply_and_ascii_stl(tmp_path):
    (tmp_path / "a.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 255\n1 0 0 0\n0 1 0 0\n3 0 1 2\n"
    )
    assert gd.load(tmp_path / "a.ply").n_faces == 1
    (tmp_path / "a.stl").write_text(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
    )
    assert gd.load(tmp_path / "a.stl").n_vertices == 3


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("empty.obj", "", "holds no faces"),
        ("points.obj", "v 0 0 0\nv 1 0 0\n", "holds no faces"),
        ("line.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "only 2 vertices"),
        ("bad.obj", "v 0 0 zero\nf 1 2 3\n", "cannot parse"),
        ("bad.off", "NOPE\n", "must start with 'OFF'"),
        ("short.off", "OFF\n3 1 0\n0 0 0\n", "announces 3 vertices"),
        ("bad.ply", "not a ply", "must start with 'ply'"),
        ("bad.stl", "garbage", "not a binary STL"),
        ("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "out of range"),
    ],
)
def test_unreadable_files(tmp_path, name, text, message):
    (tmp_path / name).write_text(text)
    with pytest.raises(gd.MeshError, match=message):
        gd.load(tmp_path / name)


def test_missing_file_and_unknown_format(tmp_path):
    with pytest.raises(gd.MeshError, match="does not exist"):
        gd.load(tmp_path / "nope.obj")
    (tmp_path / "m.xyz").write_text("1 2 3\n")
    with pytest.raises(gd.MeshError):
        gd.load(tmp_path / "m.xyz")


def test_save_rejects_fields_where_they_cannot_go(tmp_path, mesh):
    with pytest.raises(gd.InputError, match="cannot hold vertex_data"):
        gd.save(tmp_path / "m.obj", mesh, vertex_data={"d": np.zeros(mesh.n_vertices)})
    with pytest.raises(gd.InputError, match="must have shape"):
        gd.save(tmp_path / "m.ply", mesh, vertex_data={"d": np.zeros(3)})
