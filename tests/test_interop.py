"""Round trips with the mesh libraries people use (skipped for those not installed)."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd


def _mesh_and_field():
    mesh = gd.examples.icosphere(2)
    return mesh, gd.distance(mesh, 0)


def test_trimesh_round_trip():
    pytest.importorskip("trimesh")
    mesh, d = _mesh_and_field()
    t = mesh.to_trimesh({"distance": d})
    np.testing.assert_array_equal(np.asarray(t.faces), mesh.faces)
    np.testing.assert_array_equal(t.vertex_attributes["distance"], d)
    back = gd.TriangleMesh.from_any(t)
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(gd.distance(back, 0), d)


def test_meshio_round_trip():
    pytest.importorskip("meshio")
    mesh, d = _mesh_and_field()
    m = mesh.to_meshio({"distance": d})
    np.testing.assert_array_equal(m.point_data["distance"], d)
    back = gd.TriangleMesh.from_any(m)
    np.testing.assert_array_equal(back.faces, mesh.faces)


def test_pyvista_round_trip():
    pytest.importorskip("pyvista")
    mesh, d = _mesh_and_field()
    p = mesh.to_pyvista({"distance": d})
    back = gd.TriangleMesh.from_any(p)
    np.testing.assert_array_equal(back.faces, mesh.faces)
    np.testing.assert_array_equal(np.asarray(p.point_data["distance"]), d)


def test_tuple_and_bad_fields():
    mesh, d = _mesh_and_field()
    assert gd.TriangleMesh.from_any((mesh.vertices, mesh.faces)).n_faces == mesh.n_faces
    pytest.importorskip("trimesh")
    with pytest.raises(gd.InputError, match="one value per vertex"):
        mesh.to_trimesh({"bad": d[:-1]})
