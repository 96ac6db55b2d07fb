"""Source factoring on grids (Fomel, Luo & Zhao 2009): u = T0·τ with T0 the straight distance to
the seed, so the point-source singularity leaves the unknown."""

import numpy as np
import pytest

import geodesia as gd


@pytest.mark.parametrize("shape", [(101, 101), (41, 41, 41)])
@pytest.mark.parametrize("order", [1, 2])
def test_factored_point_source_is_nearly_exact_for_a_constant_cost(shape, order):
    s = tuple(n / 2 + 0.3 for n in shape)
    X = np.stack(np.mgrid[tuple(slice(0, n) for n in shape)], -1) - s
    truth = np.linalg.norm(X * [1.0, 0.7, 1.3][:len(shape)], axis=-1)
    spacing = [1.0, 0.7, 1.3][:len(shape)]
    plain = gd.grid.distance([s], shape, spacing=spacing, order=order)
    factored = gd.grid.distance([s], shape, spacing=spacing, order=order, factored=True)
    assert np.abs(factored - truth).max() < 0.03 * max(spacing) < np.abs(plain - truth).max()
    # A constant W scales the answer.
    np.testing.assert_allclose(gd.grid.distance([s], shape, spacing=spacing, order=order, factored=True,
                                                cost=np.full(shape, 2.5)), 2.5 * factored, rtol=1e-12)


def test_factored_converges_with_a_smooth_cost():
    def solve(n, **kw):
        h = 1.0 / (n - 1)
        x, y = np.mgrid[0:n, 0:n] * h
        cost = 1 + 0.5 * np.sin(2 * np.pi * x) * np.sin(2 * np.pi * y)
        seed = (0.5 / h + 0.3, 0.5 / h - 0.2)  # the same physical point on every grid
        return gd.grid.distance([seed], (n, n), spacing=h, cost=cost, **kw)[::(n - 1) // 16, ::(n - 1) // 16]

    reference = solve(513, order=2, factored=True)
    err = {f: [np.abs(solve(n, order=2, factored=f) - reference).mean() for n in (65, 129)] for f in (False, True)}
    # Converging, and no worse than without factoring (with a varying cost the seed ball's
    # constant-cost start dominates, so the gain is small there).
    assert err[True][0] > 1.8 * err[True][1] and err[True][1] <= 1.05 * err[False][1]


def test_factored_with_several_seeds_and_its_errors():
    shape = (80, 80)
    seeds = [(20.3, 20.1), (60.2, 55.7)]
    r = gd.grid.propagate(seeds, shape, factored=True)
    X = np.stack(np.mgrid[0:80, 0:80], -1).astype(float)
    d = np.stack([np.linalg.norm(X - s, axis=-1) for s in seeds])
    clear = np.abs(d[0] - d[1]) > 2  # away from the Voronoi boundary, where the seeds' T0 disagree
    np.testing.assert_allclose(r.distance[clear], d.min(0)[clear], atol=0.03)
    plain = gd.grid.distance(seeds, shape)
    assert np.abs(r.distance - d.min(0)).max() < np.abs(plain - d.min(0)).max()
    assert np.array_equal(r.labels[clear], np.argmin(d, 0)[clear])
    with pytest.raises(gd.InputError, match="factored"):
        gd.grid.distance([(5.0, 5.0)], (10, 10), metric=np.eye(2), factored=True)
