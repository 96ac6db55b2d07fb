"""Riemannian grid Fast Marching in 3D (and 2D) against closed forms.

A constant metric H has the exact distance √((x−s)ᵀH(x−s)); the pull-back H = JᵀJ of the
Euclidean metric by a diffeomorphism φ (Jacobian J) has the exact distance |φ(x) − φ(s)| when φ
maps the grid onto a convex set, and its geodesics are φ⁻¹ of straight segments.
"""

import numpy as np
import pytest

import geodesia as gd
from geodesia import _core


@pytest.mark.parametrize("dim", [2, 3])
def test_selling_decomposition_is_exact_and_nonnegative(dim):
    rng = np.random.default_rng(dim)
    for _ in range(200):
        A = rng.normal(size=(dim, dim))
        D = A @ A.T * np.exp(2 * rng.normal()) + 1e-3 * np.eye(dim)
        w, e = _core.selling(D)
        assert len(w) == (3 if dim == 2 else 6) and e.shape == (len(w), dim)
        assert np.all(w >= -1e-12 * np.abs(D).max())
        np.testing.assert_allclose(sum(wi * np.outer(ei, ei) for wi, ei in zip(w, e)), D,
                                   rtol=1e-9, atol=1e-10 * np.abs(D).max())
    with pytest.raises(ValueError, match="positive definite"):
        _core.selling(-np.eye(dim))


def _metric_error(n, H, spacing=1.0):
    s = (n / 2 + 0.3, n / 2 - 0.2, n / 2 + 0.1)
    U = gd.grid.distance([s], (n, n, n), spacing=spacing, metric=H)
    X = (np.stack(np.mgrid[0:n, 0:n, 0:n], -1) - s) * spacing
    truth = np.sqrt(np.einsum("...i,ij,...j->...", X, H, X))
    return np.abs(U - truth).mean() / truth.max()


def test_constant_3d_metric_converges():
    H = np.array([[3.0, 1.0, 0.5], [1.0, 2.0, 0.3], [0.5, 0.3, 1.0]])
    errs = [_metric_error(n, H, 1.0 / (n - 1)) for n in (17, 33, 65)]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.016  # first order: about h·log(1/h)


def test_strongly_anisotropic_3d_metric_is_monotone_and_close():
    # A needle metric (condition number 100) along a diagonal: long stencil offsets, still causal.
    v = np.array([1.0, 1.0, 1.0]) / np.sqrt(3)
    H = np.eye(3) + 99 * np.outer(v, v)
    n = 41
    r = gd.grid.propagate([(20.0, 20.0, 20.0)], (n, n, n), metric=H)
    assert r.accepted == n ** 3 and np.all(np.isfinite(r.distance)) and np.all(r.distance >= 0)
    assert _metric_error(n, H) < 0.03


def test_identity_and_conformal_metrics_match_isotropic_marching():
    n = 25
    rng = np.random.default_rng(3)
    W = 1 + rng.random((n, n, n))
    H = W[..., None, None] ** 2 * np.eye(3)
    aniso = gd.grid.distance([(12.0, 11.0, 13.0)], (n, n, n), spacing=(1.0, 0.5, 2.0), metric=H)
    iso = gd.grid.distance([(12.0, 11.0, 13.0)], (n, n, n), spacing=(1.0, 0.5, 2.0), cost=W, order=1)
    np.testing.assert_allclose(aniso, iso, rtol=1e-12)


def _pullback(points, a=0.25):
    """φ(x) = (x0, x1 + a·sin(x0), x2 + a·sin(x1)) (physical coordinates) and its metric JᵀJ."""
    x0, x1 = points[..., 0], points[..., 1]
    phi = points.copy()
    phi[..., 1] = x1 + a * np.sin(x0)
    dim = points.shape[-1]
    J = np.zeros(points.shape + (dim,))
    for k in range(dim):
        J[..., k, k] = 1
    J[..., 1, 0] = a * np.cos(x0)
    if dim == 3:
        phi[..., 2] = points[..., 2] + a * np.sin(x1)
        J[..., 2, 1] = a * np.cos(x1)
    return phi, np.einsum("...ki,...kj->...ij", J, J)


@pytest.mark.parametrize("dim", [2, 3])
def test_varying_metric_pulled_back_from_euclidean_converges(dim):
    errs = []
    for n in ((41, 81, 161) if dim == 2 else (17, 33, 49)):
        h = 8.0 / (n - 1)
        X = np.stack(np.mgrid[(slice(0, n),) * dim], -1) * h
        phi, H = _pullback(X)
        s = np.full(dim, (n - 1) / 2)
        U = gd.grid.distance([s], (n,) * dim, spacing=h, metric=H)
        phi_s, _ = _pullback(s * h)
        truth = np.linalg.norm(phi - phi_s, axis=-1)
        errs.append(np.abs(U - truth).mean() / truth.max())
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.02


@pytest.mark.parametrize("dim", [2, 3])
def test_riemannian_minimal_path_is_the_pulled_back_segment(dim):
    n = 81 if dim == 2 else 41
    h = 8.0 / (n - 1)
    X = np.stack(np.mgrid[(slice(0, n),) * dim], -1) * h
    _, H = _pullback(X, a=0.6)
    seed, end = np.full(dim, 0.2 * (n - 1)), np.full(dim, 0.85 * (n - 1))
    U = gd.grid.distance([seed], (n,) * dim, spacing=h, metric=H)
    path = gd.grid.geodesic_path(U, end, spacing=h, metric=H)
    # In φ-coordinates the path is the straight segment φ(end) → φ(seed).
    p, _ = _pullback(path * h, a=0.6)
    a, b = _pullback(end * h, a=0.6)[0], _pullback(seed * h, a=0.6)[0]
    t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    off = np.linalg.norm(p - (a + t[:, None] * (b - a)), axis=1)
    assert off.max() < 3 * h and np.linalg.norm(path[-1] - seed) < 1.5
    # Without the metric the descent follows −∇U, a different (wrong) curve.
    naive = _pullback(gd.grid.geodesic_path(U, end, spacing=h) * h, a=0.6)[0]
    tn = np.clip((naive - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    assert np.linalg.norm(naive - (a + tn[:, None] * (b - a)), axis=1).max() > 2 * off.max()


def test_path_with_unequal_spacing_is_straight_in_physical_space():
    n = 121
    U = gd.grid.distance([(10.0, 10.0)], (n, n), spacing=(1.0, 3.0))
    path = gd.grid.geodesic_path(U, (110.0, 110.0), spacing=(1.0, 3.0))
    # Straight lines stay straight in index space under the diagonal map: the diagonal i = j.
    assert np.abs(path[:, 0] - path[:, 1]).max() < 1.0


def test_3d_metric_input_errors():
    with pytest.raises(gd.InputError, match="symmetric"):
        gd.grid.distance([(1.0, 1.0, 1.0)], (4, 4, 4), metric=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(gd.InputError, match="metric must have shape"):
        gd.grid.distance([(1.0, 1.0, 1.0)], (4, 4, 4), metric=np.ones((4, 4, 3, 3, 3)))
    with pytest.raises(gd.InputError, match="metric"):
        gd.grid.geodesic_path(np.ones((4, 4, 4)), (1.0, 1.0, 1.0), metric=np.eye(2))
    # Paths check the metric as the marching does: an invertible but indefinite one is refused.
    with pytest.raises(gd.InputError, match="not positive definite"):
        gd.grid.geodesic_path(np.ones((4, 4, 4)), (1.0, 1.0, 1.0), metric=np.diag([1.0, -1.0, 1.0]))


def _needle(dim, cond=100.0):
    v = np.ones(dim) / np.sqrt(dim)
    v[-1] *= 0.5
    v /= np.linalg.norm(v)
    return np.eye(dim) + (cond - 1) * np.outer(v, v)


@pytest.mark.parametrize("dim", [2, 3])
def test_long_stencil_offsets_do_not_jump_over_thin_walls(dim):
    n = 31 if dim == 3 else 61
    H = _needle(dim)
    w, e = _core.selling(np.linalg.inv(H))
    assert np.abs(e[:, -1]).max() >= 2  # the stencil does reach across a one-cell wall
    mask = np.zeros((n,) * dim, bool)
    mask[(slice(None),) * (dim - 1) + (n // 2 + 3,)] = True  # a full wall along the last axis
    seed = np.full(dim, n / 2)
    r = gd.grid.propagate([seed], (n,) * dim, metric=H, mask=mask)
    behind = r.distance[(Ellipsis, slice(n // 2 + 4, None))]
    assert np.all(np.isinf(behind)) and np.all(np.isfinite(r.distance[(Ellipsis, slice(0, n // 2 + 3))]))


def test_diagonal_steps_do_not_squeeze_between_corner_touching_cells():
    n = 41
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    R = np.array([[c, -s], [s, c]])
    H = R @ np.diag([1.0, 6.0]) @ R.T  # its stencil has diagonal offsets
    i, j = np.mgrid[0:n, 0:n]
    mask = i + j == n  # an anti-diagonal wall of cells touching at their corners only
    r = gd.grid.propagate([(10.0, 10.0)], (n, n), metric=H, mask=mask)
    assert np.all(np.isinf(r.distance[i + j > n])) and np.all(np.isfinite(r.distance[i + j < n]))


def test_wall_with_a_gap_forces_the_detour():
    n = 81
    H = _needle(2, 25.0)
    mask = np.zeros((n, n), bool)
    mask[:, 50] = True
    mask[70:73, 50] = False  # a gap near the bottom edge
    seed = np.array([20.0, 30.0])
    U = gd.grid.distance([seed], (n, n), metric=H, mask=mask)
    # Constant metric: the shortest path is straight to a point of the gap, then straight on.
    gap = np.array([[g, 50.0] for g in np.linspace(69.5, 72.5, 31)])
    norm = lambda v: np.sqrt(np.einsum("...i,ij,...j->...", v, H, v))  # noqa: E731
    pts = np.stack(np.mgrid[0:n, 51:n], -1).reshape(-1, 2).astype(float)
    lower = np.min(norm(gap[None, :, :] - seed) + norm(pts[:, None, :] - gap[None, :, :]), axis=1)
    got = U[:, 51:].reshape(-1)
    assert np.all(np.isfinite(got))
    assert np.all(got >= 0.97 * lower)
    direct = norm(pts - seed)
    assert np.median(got / direct) > 1.2  # far from the straight-through (tunnelling) values


def test_core_refuses_bad_arrays_without_crashing():
    f = _core.anisotropic_grid_fast_marching
    i64, u8, i32 = np.int64, np.uint8, np.int32
    shape, sp = np.array([4, 4, 4], i64), np.ones(3)
    seeds, labels = np.full((1, 3), 1.0), np.zeros(1, i32)
    none, no_t = np.zeros(0, u8), np.zeros(0, i64)
    eye = np.eye(3).ravel()
    bad = [
        (np.array([4, 4, 4, 4], i64), np.ones(4), seeds, labels, eye, none, 3.0, np.inf, no_t),  # 4D
        (shape, sp, np.full((1, 2), 1.0), labels, eye, none, 3.0, np.inf, no_t),  # seed of the wrong dimension
        (shape, sp, seeds, labels, np.ones(5), none, 3.0, np.inf, no_t),  # metric size
        (shape, sp, seeds, labels, np.full(9, np.nan), none, 3.0, np.inf, no_t),  # NaN metric
        (shape, sp, seeds, labels, np.array([[1, .5, 0], [0, 1, 0], [0, 0, 1.]]).ravel(), none, 3.0, np.inf, no_t),  # asymmetric
        (shape, sp, seeds, labels, np.diag([1.0, 1.0, -1.0]).ravel(), none, 3.0, np.inf, no_t),  # indefinite
        (shape, sp, np.full((1, 3), 9.0), labels, eye, none, 3.0, np.inf, no_t),  # seed outside
        (shape, sp, seeds, labels, eye, np.zeros(3, u8), 3.0, np.inf, no_t),  # mask size
        (shape, sp, seeds, labels, eye, none, 3.0, np.inf, np.array([64], i64)),  # target out of range
        (np.array([0, 4, 4], i64), sp, seeds, labels, eye, none, 3.0, np.inf, no_t),  # empty axis
        (np.array([1 << 20, 1 << 20, 4], i64), sp, seeds, labels, eye, none, 3.0, np.inf, no_t),  # too large
    ]
    for args in bad:
        with pytest.raises(ValueError):
            f(*args)


def test_selling_on_extreme_and_invalid_matrices_never_crashes():
    rng = np.random.default_rng(11)
    for dim in (2, 3):
        for _ in range(300):
            Q, _ = np.linalg.qr(rng.normal(size=(dim, dim)))
            spread = rng.choice([3.0, 8.0])  # condition numbers up to 1e6, or up to 1e16
            lam = 10.0 ** rng.uniform(-spread, spread, dim)
            D = Q @ np.diag(lam) @ Q.T
            D = 0.5 * (D + D.T)
            try:
                w, e = _core.selling(D)
            except ValueError as exc:  # too anisotropic for integer offsets, or not SPD after round-off
                assert "anisotropic" in str(exc) or "positive definite" in str(exc) or "diverged" in str(exc)
                continue
            assert np.all(np.isfinite(w))
            if spread == 3.0:  # well inside double precision: the decomposition is exact
                assert np.all(w >= -1e-9 * np.abs(D).max())
                np.testing.assert_allclose(sum(wi * np.outer(ei, ei) for wi, ei in zip(w, e)), D,
                                           rtol=1e-7, atol=1e-9 * np.abs(D).max())
        for bad in (np.full((dim, dim), np.nan), np.zeros((dim, dim)), -np.eye(dim), np.full((dim, dim), np.inf)):
            with pytest.raises(ValueError):
                _core.selling(bad)
