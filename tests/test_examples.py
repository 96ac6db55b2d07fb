"""The analytic oracles of gd.examples are themselves checked: they must be trusted by every method."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd


def test_plane_oracle_is_euclidean():
    m = gd.examples.plane_grid(7, 5, width=2.0, height=1.0, jitter=0.3)
    d = m.analytic_distance(3)
    np.testing.assert_allclose(d, np.linalg.norm(m.vertices - m.vertices[3], axis=1), rtol=1e-14)
    p = gd.SurfacePoint(4, [0.2, 0.3, 0.5])
    np.testing.assert_allclose(m.analytic_distance(p), np.linalg.norm(m.vertices - p.position(m), axis=1))


def test_cylinder_oracle_unrolls():
    n, r = 16, 1.0
    m = gd.examples.cylinder(n, 3, radius=r, height=1.0)
    chord = 2 * r * np.sin(np.pi / n)
    d = m.analytic_distance(0)
    assert np.isclose(d[1], chord) and np.isclose(d[n - 1], chord)  # both ways round
    assert np.isclose(d[n // 2], n // 2 * chord)  # halfway round
    assert np.isclose(d[n], 0.5)  # straight up one ring (height 1, 3 rings)
    assert np.isclose(d[2 * n + 3], np.hypot(3 * chord, 1.0))


def test_cylinder_oracle_face_point_across_the_seam():
    m = gd.examples.cylinder(8, 3)
    seam = next(f for f in range(m.n_faces) if {0, 7} <= set(m.faces[f].tolist()))
    p = gd.SurfacePoint(seam, [1 / 3] * 3)
    d = m.analytic_distance(p)
    # Developable: distances to the face's own corners are Euclidean in 3D too.
    for c in m.faces[seam]:
        assert np.isclose(d[c], np.linalg.norm(m.vertices[c] - p.position(m)))


def test_cone_oracle():
    m = gd.examples.cone(12, 3, radius=1.0, height=1.0)
    slant = np.sqrt(2.0)
    d = m.analytic_distance(0)  # from the apex: slant distance along the sides
    np.testing.assert_allclose(d[1:], np.repeat(np.arange(1, 4) / 3 * slant, 12), rtol=1e-12)
    # Neighbouring base vertices: the base edge length.
    base = 1 + 2 * 12
    assert np.isclose(m.analytic_distance(base)[base + 1], np.linalg.norm(m.vertices[base] - m.vertices[base + 1]))
    # Face points agree with Euclidean distance to their own face's corners.
    p = gd.SurfacePoint(20, [0.2, 0.3, 0.5])
    for c in m.faces[20]:
        assert np.isclose(m.analytic_distance(p)[c], np.linalg.norm(m.vertices[c] - p.position(m)))


def test_hole_oracle_goes_around():
    m = gd.examples.plane_with_hole(11, hole=(0.4, 0.6))
    xy = m.vertices[:, :2]
    s = int(np.argmin(np.linalg.norm(xy - [0.5, 0.0], axis=1)))
    t = int(np.argmin(np.linalg.norm(xy - [0.5, 1.0], axis=1)))
    d = m.analytic_distance(s)[t]
    around = 2 * np.hypot(0.1, 0.4) + 0.2  # to a bottom corner, up the side, to the top
    assert np.isclose(d, around)
    # Visible points are Euclidean.
    u = int(np.argmin(np.linalg.norm(xy - [1.0, 0.0], axis=1)))
    assert np.isclose(m.analytic_distance(s)[u], 0.5)


def test_oracles_are_lipschitz_and_below_graph(example_mesh):
    """True geodesic distance: 1-Lipschitz along edges and never above the graph distance."""
    m = example_mesh
    if not m.has_analytic_distance:
        pytest.skip("no oracle")
    d = m.analytic_distance(0)
    e = m.edges
    # The sphere's oracle measures arcs, which exceed the chords by a known factor.
    slack = 1 + 1e-9 if m.analytic_is_exact else 1 + m.edge_lengths.max() ** 2 / 20
    assert np.all(np.abs(d[e[:, 0]] - d[e[:, 1]]) <= m.edge_lengths * slack + 1e-12)
    if m.analytic_is_exact:
        assert np.all(d <= gd.distance(m, 0) * (1 + 1e-12) + 1e-12)
    assert d[0] == pytest.approx(0.0, abs=1e-12)


def test_sphere_oracle_is_great_circle():
    m = gd.examples.icosphere(2, radius=2.0)
    d = m.analytic_distance(0)
    antipode = int(np.argmin(m.vertices @ m.vertices[0]))
    assert np.isclose(d[antipode], 2.0 * np.pi)
    assert not m.analytic_is_exact


def test_torus_has_no_oracle():
    m = gd.examples.torus(8, 6)
    assert not m.has_analytic_distance
    with pytest.raises(NotImplementedError):
        m.analytic_distance(0)


def test_bad_example_arguments():
    with pytest.raises(ValueError, match="nx must be an integer >= 2"):
        gd.examples.plane_grid(1, 5)
    with pytest.raises(ValueError, match="grid lines"):
        gd.examples.plane_with_hole(10)
