"""Grid Fast Marching: convergence to Euclidean, spacing, obstacles, costs, labels, paths, metrics."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd


def euclid(shape, seed, spacing=(1.0, 1.0)):
    grids = np.meshgrid(*[np.arange(n) for n in shape], indexing="ij")
    return np.sqrt(sum(((g - s) * h) ** 2 for g, s, h in zip(grids, seed, spacing)))


@pytest.mark.parametrize("order, min_rate", [(1, 0.55), (2, 0.85)])
def test_point_source_converges(order, min_rate):
    errors, hs = [], []
    for n in (33, 65, 129, 257):
        seed = (n / 2 + 0.3, n / 2 - 0.2)
        h = 1 / (n - 1)
        U = gd.grid.distance([seed], (n, n), spacing=h, order=order)
        errors.append(np.abs(U - euclid((n, n), seed, (h, h))).mean())
        hs.append(h)
    rate = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert rate > min_rate, f"observed order {rate:.2f}"
    if order == 2:
        assert errors[-1] < 1e-3


def test_second_order_beats_first_and_anisotropic_spacing_3d():
    shape, spacing = (40, 30, 20), (1.0, 2.5, 0.7)
    seed = (10.2, 14.7, 9.5)
    truth = euclid(shape, seed, spacing)
    e1 = np.abs(gd.grid.distance([seed], shape, spacing, order=1) - truth).mean()
    e2 = np.abs(gd.grid.distance([seed], shape, spacing, order=2) - truth).mean()
    assert e2 < e1 / 2 and e2 < 0.01 * truth.max()


def test_plane_wave_is_exact_with_order_one_along_axes():
    # Seeds along a whole column: the distance is exactly |j - j0| * h.
    n = 20
    seeds = [(i, 5.0) for i in range(n)]
    U = gd.grid.distance(seeds, (n, n), spacing=0.5, order=1)
    np.testing.assert_allclose(U, np.broadcast_to(np.abs(np.arange(n) - 5.0) * 0.5, (n, n)), atol=1e-12)


def test_wall_with_a_gap():
    n = 81
    mask = np.zeros((n, n), bool)
    mask[:60, 40] = True  # a wall from the top, open below row 60
    U = gd.grid.distance([(10.0, 10.0)], (n, n), mask=mask, order=2)
    assert np.all(np.isinf(U[mask]))
    gap = np.array([60.0, 40.0])
    target = (10, 70)
    detour = np.hypot(*(gap - [10, 10])) + np.hypot(*(np.array(target) - gap))
    assert U[target] == pytest.approx(detour, rel=0.02)
    assert U[target] > np.hypot(0, 60) * 1.5  # far longer than through the wall


def test_cost_scales_distance_and_speed_is_its_inverse():
    shape = (50, 50)
    U1 = gd.grid.distance([(25.0, 25.0)], shape)
    U3 = gd.grid.distance([(25.0, 25.0)], shape, cost=np.full(shape, 3.0))
    np.testing.assert_allclose(U3, 3 * U1, rtol=1e-12)
    np.testing.assert_allclose(gd.grid.distance([(25.0, 25.0)], shape, speed=np.full(shape, 0.5)), 2 * U1, rtol=1e-12)


def test_random_rough_costs_never_fail():
    rng = np.random.default_rng(0)
    for order in (1, 2):
        cost = rng.uniform(0.01, 10.0, (128, 128))
        r = gd.grid.propagate([(64.0, 64.0)], cost.shape, cost=cost, order=order)
        assert np.all(np.isfinite(r.distance)) and np.all(r.distance >= 0)


def test_voronoi_labels_match_brute_force():
    shape = (60, 70)
    seeds = [(5.0, 5.0), (50.0, 60.0), (30.5, 10.2)]
    r = gd.grid.propagate(seeds, shape)
    truth = np.array([euclid(shape, s) for s in seeds])
    agree = r.labels == truth.argmin(axis=0)
    assert agree.mean() > 0.98
    np.testing.assert_allclose(r.distance, truth.min(axis=0), atol=1.0)


def test_targets_and_max_distance():
    shape = (200, 200)
    r = gd.grid.propagate([(0.0, 0.0)], shape, targets=[(5, 5)])
    assert np.isfinite(r.distance[5, 5]) and r.accepted < 200
    U = gd.grid.distance([(100.0, 100.0)], shape, max_distance=20.0)
    assert np.all(np.isinf(U[np.hypot(*np.mgrid[0:200, 0:200] - 100) > 22]))


def test_bad_arguments():
    with pytest.raises(gd.InputError, match="outside the grid"):
        gd.grid.distance([(100.0, 1.0)], (10, 10))
    with pytest.raises(gd.InputError, match="cost"):
        gd.grid.distance([(1.0, 1.0)], (10, 10), cost=np.zeros((10, 10)))
    with pytest.raises(gd.InputError, match="shape"):
        gd.grid.distance([(1.0, 1.0)], (10,))
    with pytest.raises(gd.InputError, match="order"):
        gd.grid.distance([(1.0, 1.0)], (10, 10), order=3)


def test_path_on_uniform_metric_is_straight():
    shape = (101, 101)
    U = gd.grid.distance([(10.0, 10.0)], shape)
    path = gd.grid.geodesic_path(U, (90.0, 70.0))
    assert np.linalg.norm(path[-1] - [10, 10]) < 1.5
    # Distance of every point to the straight line through start and seed.
    a, b = np.array([90.0, 70.0]), np.array([10.0, 10.0])
    t = (path - b) @ (a - b) / ((a - b) @ (a - b))
    off = np.linalg.norm(path - (b + t[:, None] * (a - b)), axis=1)
    assert off.max() < 1.0


def test_vessel_extraction_stays_in_the_structure():
    n = 128
    i, j = np.mgrid[0:n, 0:n]
    centre = 64 + 30 * np.sin(j / n * 2 * np.pi)  # a sinuous bright vessel
    image = np.exp(-((i - centre) ** 2) / 8.0)
    W = gd.grid.metrics.intensity_potential(image, 1.0, eps=1e-3)
    start, end = (centre[0, 2], 2.0), (centre[0, n - 3], float(n - 3))
    U = gd.grid.distance([start], (n, n), cost=W)
    path = gd.grid.geodesic_path(U, end)
    rows, cols = path[:, 0], path[:, 1]
    expected = 64 + 30 * np.sin(cols / n * 2 * np.pi)
    assert np.abs(rows - expected).max() < 3.0


def test_agrees_with_scikit_fmm():
    skfmm = pytest.importorskip("skfmm")
    n = 101
    phi = np.ones((n, n))
    phi[:, :10] = -1  # a straight front along the grid
    theirs = skfmm.distance(phi, dx=1.0, order=1)
    ours = gd.grid.distance([(i, 9.5) for i in range(n)], (n, n), order=1)
    np.testing.assert_allclose(ours[:, 10:], theirs[:, 10:], atol=1e-9)


def test_seeding_does_not_jump_a_thin_wall():
    n = 30
    mask = np.zeros((n, n), bool)
    mask[:, 16] = True  # a full wall right next to the seed: the right side is unreachable
    U = gd.grid.distance([(15.0, 15.0)], (n, n), mask=mask)
    assert np.all(np.isinf(U[:, 17:]))


# ---------------------------------------------------------------------- anisotropic metrics
@pytest.mark.parametrize("H", [[[1.0, 0.9], [0.9, 1.0]], [[10.0, 3.0], [3.0, 1.5]], [[100.0, 0.0], [0.0, 1.0]],
                               [[1.0, -0.99], [-0.99, 1.0]]])
def test_selling_decomposition_and_constant_metric(H):
    from geodesia import _core

    H = np.array(H)
    D = np.linalg.inv(H)
    w, e = _core.selling(D)
    assert np.all(w >= -1e-14)
    np.testing.assert_allclose(sum(wi * np.outer(ei, ei) for wi, ei in zip(w, e)), D, rtol=1e-12, atol=1e-14)
    n, s = 121, (60.3, 60.2)
    U = gd.grid.distance([s], (n, n), metric=H)
    X = np.stack(np.mgrid[0:n, 0:n], -1) - s
    truth = np.sqrt(np.einsum("...i,ij,...j->...", X, H, X))
    assert np.abs(U - truth).mean() < 0.01 * truth.max()


def test_anisotropic_converges_and_identity_matches_isotropic():
    H = np.array([[4.0, 1.5], [1.5, 1.0]])
    errs = []
    for n in (41, 81, 161):
        s = (n / 2 + 0.3, n / 2 - 0.1)
        h = 1 / (n - 1)
        U = gd.grid.distance([s], (n, n), spacing=h, metric=H)
        X = (np.stack(np.mgrid[0:n, 0:n], -1) - s) * h
        errs.append(np.abs(U - np.sqrt(np.einsum("...i,ij,...j->...", X, H, X))).mean())
    assert errs[0] > errs[1] > errs[2]
    iso = gd.grid.distance([(30.0, 30.0)], (60, 60), order=1)
    np.testing.assert_allclose(gd.grid.distance([(30.0, 30.0)], (60, 60), metric=np.eye(2)), iso, rtol=1e-12)


def test_varying_metric_and_errors():
    n = 64
    H = np.zeros((n, n, 2, 2))
    H[..., 0, 0], H[..., 1, 1] = 1.0, np.linspace(1, 9, n)[None, :]
    U = gd.grid.distance([(32.0, 32.0)], (n, n), metric=H)
    assert np.all(np.isfinite(U)) and U[32, 63] > U[63, 32]  # moving along axis 1 costs more
    with pytest.raises(gd.InputError, match="positive definite"):
        gd.grid.distance([(1.0, 1.0)], (8, 8), metric=[[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(gd.InputError, match="metric must have shape"):
        gd.grid.distance([(1.0, 1.0, 1.0)], (4, 4, 4), metric=np.eye(2))
    with pytest.raises(gd.InputError, match="positive definite"):
        gd.grid.distance([(1.0, 1.0, 1.0)], (4, 4, 4), metric=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(gd.InputError, match="not both"):
        gd.grid.distance([(1.0, 1.0)], (8, 8), metric=np.eye(2), cost=np.ones((8, 8)))


def test_metric_field_validation_names_the_first_bad_node():
    """The boundary check (one C++ pass): non-finite or asymmetric tensors anywhere are reported
    before the first non-SPD node, which is named; 2D and 3D."""
    n = 16
    for d in (2, 3):
        shape = (n,) * d
        H = np.broadcast_to(np.eye(d), shape + (d, d)).copy()
        flat = H.reshape(-1, d, d)
        flat[37] = -np.eye(d)  # not positive definite
        flat[41, 0, 0] = 0.0   # not positive definite either, later
        with pytest.raises(gd.InputError, match="metric at node 37 is not positive definite"):
            gd.grid.distance([(1.0,) * d], shape, metric=H)
        flat[200, 0, d - 1] = 0.3  # asymmetric: found first, wherever it is
        with pytest.raises(gd.InputError, match="finite and symmetric"):
            gd.grid.distance([(1.0,) * d], shape, metric=H)
        flat[200, 0, d - 1] = np.nan
        with pytest.raises(gd.InputError, match="finite and symmetric"):
            gd.grid.distance([(1.0,) * d], shape, metric=H)
        assert gd.grid.marching.check_metric(np.eye(d), shape, "x").shape == (d, d)


# ---------------------------------------------------------------------- 2D shapes
def _arm(angle: float, n: int = 160) -> np.ndarray:
    """Two 60×14 bars joined at a disc: an articulated shape (bent by ``angle`` at the joint)."""
    i, j = np.mgrid[0:n, 0:n].astype(float)
    c = np.array([80.0, 80.0])
    first = (np.abs(i - c[0]) <= 7) & (j >= c[1] - 60) & (j <= c[1])
    d = np.array([np.sin(angle), np.cos(angle)])  # direction of the second bar
    rel = np.stack([i - c[0], j - c[1]], -1)
    along = rel @ d
    across = np.abs(rel @ np.array([-d[1], d[0]]))
    second = (along >= 0) & (along <= 60) & (across <= 7)
    joint = np.hypot(i - c[0], j - c[1]) <= 7
    return first | second | joint


def test_shape_eccentricity_is_articulation_invariant_and_discriminative():
    straight, bent = _arm(0.0), _arm(np.pi / 3)
    disc = np.hypot(*(np.mgrid[0:160, 0:160] - 80.0)) <= 45
    e = [gd.grid.shape_eccentricity(s, n_samples=24) for s in (straight, bent, disc)]
    h = [gd.eccentricity_histogram(x.values, bins=16) for x in e]
    assert gd.histogram_distance(h[0], h[1]) < 0.5 * gd.histogram_distance(h[0], h[2])
    assert gd.retrieve(h[1], [h[2], h[0]])[0] == 1
    # The eccentricity of the straight bar's centre is about half its length (61 + 60 px).
    assert e[0].values[80, 80] == pytest.approx(61.0, rel=0.1)
    assert np.all(np.isinf(e[0].values[~straight]))
    a = gd.grid.shape_eccentricity(straight, n_samples=24, alpha=2.0)
    assert np.all(np.isfinite(a.values[straight]))


def test_shape_distance_goes_around_the_bend():
    bent = _arm(np.pi / 2)  # an L
    d = gd.grid.shape_distance(bent, (80.0, 22.0))
    tip = (80 + 58, 80)  # the far end of the second bar
    assert d[tip] > np.hypot(58, 58)  # cannot cut the corner


def test_heuristic_propagation_trades_nodes_for_accuracy():
    shape, seed, target = (200, 200), (10, 10), (190, 175)
    full = gd.grid.propagate([seed], shape, targets=[target])
    fast = gd.grid.propagate([seed], shape, targets=[target], heuristic=True)
    careful = gd.grid.propagate([seed], shape, targets=[target], heuristic=0.6)
    u = full.distance[target]
    assert fast.accepted < 0.4 * full.accepted  # the front heads for the target
    assert abs(fast.distance[target] / u - 1) < 0.1
    assert careful.accepted < full.accepted and abs(careful.distance[target] / u - 1) < 1e-3
    with pytest.raises(gd.InputError, match="exactly one target"):
        gd.grid.distance([seed], shape, heuristic=True)
    with pytest.raises(gd.InputError, match="weight"):
        gd.grid.distance([seed], shape, targets=[target], heuristic=1.5)
