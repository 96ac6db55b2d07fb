"""The sources/targets normaliser: accepted forms and the errors that name the bad entry."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd
from geodesia.points import as_points


@pytest.fixture
def mesh():
    return gd.examples.plane_grid(4, 4)


def test_accepted_forms(mesh):
    assert as_points(mesh, 3, "t").vertex.tolist() == [3]
    assert as_points(mesh, np.int32(3), "t").vertex.tolist() == [3]
    assert as_points(mesh, [1, 2], "t").vertex.tolist() == [1, 2]
    assert as_points(mesh, np.array([1, 2], np.uint8), "t").vertex.tolist() == [1, 2]
    p = as_points(mesh, gd.SurfacePoint(0, [0.2, 0.3, 0.5]), "t")
    assert p.vertex.tolist() == [-1] and p.face.tolist() == [0]
    mixed = as_points(mesh, [5, gd.SurfacePoints([0, 1], [[0.5, 0.5, 0], [0.1, 0.1, 0.8]])], "t")
    assert mixed.vertex.tolist() == [5, -1, -1]


def test_corner_barycentric_becomes_vertex(mesh):
    p = as_points(mesh, gd.SurfacePoint(2, [0, 1, 0]), "t")
    assert p.vertex.tolist() == [int(mesh.faces[2, 1])]


def test_positions(mesh):
    p = gd.SurfacePoint(0, [0.2, 0.3, 0.5])
    expected = np.array([0.2, 0.3, 0.5]) @ mesh.vertices[mesh.faces[0]]
    assert np.allclose(p.position(mesh), expected)


@pytest.mark.parametrize(
    "sources, message",
    [
        (16, r"sources=16 is out of range for a mesh with 16 vertices"),
        (-1, "out of range"),
        ([0, 99], r"sources\[1\]=99 is out of range"),
        (np.array([0, 20]), r"sources\[1\]=20 is out of range"),
        (1.5, "not a vertex index"),
        ([0, 1.5], r"sources\[1\]=1.5 is not a vertex index"),
        (np.array([0.0, 1.0]), "must be integer vertex indices"),
        (True, "not a vertex index"),
        ([], "sources is empty"),
        (np.zeros((2, 2), int), "one-dimensional"),
        (gd.SurfacePoint(99, [1 / 3] * 3), "face 99 is out of range"),
        (gd.SurfacePoint(0, [0.5, 0.6, 0.1]), "must be >= 0 and sum to 1"),
        (gd.SurfacePoint(0, [-0.5, 1.0, 0.5]), "must be >= 0"),
        (gd.SurfacePoint(0, [np.nan, 0.5, 0.5]), "not finite"),
        (gd.SurfacePoint(0, [0.5, 0.5]), "3 barycentric"),
        ("abc", "not a vertex index"),
    ],
)
def test_bad_sources(mesh, sources, message):
    with pytest.raises(gd.InputError, match=message):
        gd.distance(mesh, sources)


def test_surface_points_from_vertices(mesh):
    sp = gd.SurfacePoints.from_vertices(mesh, [0, 5])
    assert np.allclose(sp.positions(mesh), mesh.vertices[[0, 5]])
