"""Applications: Voronoi, farthest point sampling, eccentricity and retrieval, fuzzy geodesics,
kernels, cut locus."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd


def test_voronoi_labels_are_argmin_and_boundaries_equidistant():
    m = gd.examples.plane_grid(41, 41, jitter=0.2, seed=1)
    seeds = [0, 1680, 820, 40]
    vd = gd.voronoi(m, seeds, method="virtual_source")
    fields = np.array([gd.distance(m, s, method="virtual_source") for s in seeds])
    agree = vd.labels == fields.argmin(axis=0)
    assert agree.mean() > 0.995  # ties on the bisectors may go either way
    np.testing.assert_allclose(vd.distance, fields.min(axis=0), atol=1e-9)
    exact = np.array([np.linalg.norm(m.vertices[:, :2] - m.vertices[s, :2], axis=1) for s in seeds])
    for (a, b), segs in vd.boundaries.items():
        pts = segs.reshape(-1, 3)[:, :2]
        da = np.linalg.norm(pts - m.vertices[seeds[a], :2], axis=1)
        db = np.linalg.norm(pts - m.vertices[seeds[b], :2], axis=1)
        assert np.abs(da - db).max() < 0.01  # on the bisector, up to the method's error
    adj = vd.adjacency.toarray()
    assert (adj == adj.T).all() and adj[0, 2] and adj[1, 2]  # the centre cell touches both corners' cells
    assert not adj[0, 1]  # opposite corners do not meet
    lines = vd.boundary_polylines()
    assert all(len(line) >= 2 for pair in lines.values() for line in pair)
    assert exact.shape == fields.shape


def test_voronoi_rejects_heat_labels():
    m = gd.examples.plane_grid(5, 5)
    with pytest.raises(gd.InputError, match="labels"):
        gd.voronoi(m, [0, 24], method="heat")


def test_farthest_point_sampling_properties():
    m = gd.examples.plane_grid(31, 31)
    fps = gd.farthest_point_sampling(m, 25, start=0)
    assert len(fps.samples) == 25 and len(set(fps.samples.tolist())) == 25
    assert np.all(np.diff(fps.radii) <= 1e-12)  # covering radius never grows
    full = np.min([gd.distance(m, int(s), method="fast_marching") for s in fps.samples], axis=0)
    np.testing.assert_allclose(fps.distance, full, rtol=1e-12, atol=1e-12)  # the local updates are exact
    # ε-separation: each sample was at distance = the covering radius before it was added.
    solver = gd.FastMarchingSolver(m)
    for k in range(1, 25):
        d_prev = np.min([solver.distance(int(s)) for s in fps.samples[:k]], axis=0)
        assert d_prev[fps.samples[k]] == pytest.approx(fps.radii[k - 1])
    by_eps = gd.farthest_point_sampling(m, epsilon=0.2, start=0)
    assert by_eps.radii[-1] <= 0.2 and by_eps.radii[-2] > 0.2


def test_sampling_density_follows_the_metric():
    m = gd.examples.plane_grid(41, 41)
    w = np.where(m.vertices[:, 0] < 0.5, 4.0, 1.0)  # distances 4× longer on the left half
    fps = gd.farthest_point_sampling(m, 40, metric=w, start=0)
    left = np.sum(m.vertices[fps.samples, 0] < 0.5)
    assert left > 30
    with pytest.raises(gd.InputError, match="metric"):
        gd.farthest_point_sampling(m, 5, metric=-w)
    with pytest.raises(gd.InputError, match="give n"):
        gd.farthest_point_sampling(m)


def test_sampling_covers_every_component():
    a = gd.examples.icosphere(2)
    v = np.vstack([a.vertices, a.vertices + [5, 0, 0]])
    f = np.vstack([a.faces, a.faces + a.n_vertices])
    m = gd.TriangleMesh(v, f)
    fps = gd.farthest_point_sampling(m, 10, start=0)
    assert np.all(np.isfinite(fps.distance))
    assert np.any(fps.samples >= a.n_vertices) and np.any(fps.samples < a.n_vertices)


def test_eccentricity_on_sphere_is_pi_r_within_its_bracket():
    m = gd.examples.icosphere(3)
    e = gd.eccentricity(m, n_samples=96)
    assert np.all(e.values <= e.upper + 1e-12)
    # Within the bracket [E − ε, E], with E the fast-marching distance (about 1 % below π here).
    assert np.all(e.values >= np.pi - e.radius - 0.05) and np.all(e.values <= np.pi + 0.02)
    assert np.all(e.upper >= np.pi - 0.05)


def test_eccentricity_histograms_tell_shapes_apart_and_survive_bending():
    def capsule(bend: float) -> gd.TriangleMesh:
        c = gd.examples.cylinder(24, 25, radius=0.3, height=3.0)
        v = np.asarray(c.vertices).copy()
        # Bend the upper half about the x axis: an articulation (isometric away from the joint).
        upper = v[:, 2] > 1.5
        z, y = v[upper, 2] - 1.5, v[upper, 1]
        v[upper, 1] = y * np.cos(bend) - z * np.sin(bend)
        v[upper, 2] = 1.5 + y * np.sin(bend) + z * np.cos(bend)
        return gd.TriangleMesh(v, c.faces)

    straight, bent = capsule(0.0), capsule(0.8)
    disk = gd.examples.plane_grid(25, 25)
    h = [gd.eccentricity_histogram(gd.eccentricity(x, n_samples=24).values, bins=16) for x in (straight, bent, disk)]
    assert gd.histogram_distance(h[0], h[1]) < 0.5 * gd.histogram_distance(h[0], h[2])
    assert gd.retrieve(h[1], [h[2], h[0]], k=1)[0] == 1
    alpha = gd.eccentricity(straight, n_samples=24, alpha=2.0)
    assert np.all(np.isfinite(alpha.values)) and alpha.values.min() > 0


def test_fuzzy_geodesic_peaks_on_the_path():
    m = gd.examples.plane_grid(41, 41)
    p, q = 0, 40  # along the bottom edge: the geodesic is that edge
    g = gd.fuzzy_geodesic(m, p, q, sigma=0.02)
    assert np.all(g[:41] > 0.99)
    assert g[40 * 41 + 20] < 1e-3
    both = gd.fuzzy_intersection(g, gd.fuzzy_geodesic(m, 20, 40 * 41 + 20, sigma=0.02))
    assert both.argmax() == 20 and both.max() > 0.99
    with pytest.raises(gd.InputError, match="sigma"):
        gd.fuzzy_geodesic(m, p, q, sigma=0)


def test_geodesic_kernels_positive_definiteness():
    plane = gd.examples.plane_grid(8, 8)
    sphere = gd.examples.icosphere(2)
    D_plane = np.array([plane.analytic_distance(i) for i in range(0, 64, 3)])[:, ::3]
    K = gd.geodesic_kernel(D_plane, "gaussian", lam=4.0)  # flat: PD
    assert gd.apps.smallest_eigenvalue(K) > -1e-8
    idx = np.arange(0, sphere.n_vertices, 2)
    D_sphere = np.array([sphere.analytic_distance(int(i))[idx] for i in idx])
    with pytest.warns(gd.GeodesiaWarning, match="not positive definite"):
        gd.geodesic_kernel(D_sphere, "gaussian", lam=0.3)  # curved: not PD for some λ
    for lam in (0.1, 0.3, 3.0):  # great-circle distance is CND on spheres: Laplacian PD for every λ
        assert gd.apps.smallest_eigenvalue(gd.geodesic_kernel(D_sphere, "laplacian", lam=lam)) > -1e-8
    with pytest.raises(gd.InputError, match="square"):
        gd.geodesic_kernel(np.zeros((2, 3)))


def test_cut_locus_on_a_cylinder_is_the_opposite_line():
    m = gd.examples.cylinder(48, 17, radius=1.0, height=2.0)
    source = 8 * 48  # at angle 0, mid height
    d = gd.distance(m, source, method="fast_marching")
    segs = gd.cut_locus(m, d)
    assert len(segs) >= 10
    pts = segs.reshape(-1, 3)
    np.testing.assert_allclose(pts[:, 0], -1.0, atol=0.15)  # the line at angle π
    assert pts[:, 2].min() < 0.3 and pts[:, 2].max() > 1.7  # running the whole height
