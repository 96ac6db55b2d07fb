"""Grid Fast Marching against a plain textbook implementation (heapq, one state per node).

The C++ front is tuned (one value array holding accepted and negated tentative values, pushes
deferred while an upwind neighbour waits in the queue, bound-check-free interior updates); none
of that may change a value. The reference below is Sethian's algorithm as written: accept the
smallest tentative node, update its non-accepted neighbours with the Rouy–Tourin first-order
solve, and (order 2) recompute the accepted node with the upwind second-order differences.
"""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
import pytest

import geodesia as gd


def causal_solve(terms, rhs):
    """Σ c (u − w)² = rhs over the causal subset of (w, c) terms, supports in increasing order."""
    terms = sorted(t for t in terms if math.isfinite(t[0]))
    u = math.inf
    a = b = g = 0.0
    for m, (w, c) in enumerate(terms):
        if m > 0 and u <= w:
            break
        a, b, g = a + c, b + c * w, g + c * w * w
        u = (b + math.sqrt(max(b * b - a * (g - rhs), 0.0))) / a
    return u


def reference_march(shape, spacing, cost, seed, order, radius=3.0):
    shape, d = tuple(shape), len(shape)
    value = np.full(shape, math.inf)
    accepted = np.zeros(shape, bool)
    frozen = np.zeros(shape, bool)
    heap = []
    nearest = tuple(min(n - 1, max(0, round(s))) for s, n in zip(seed, shape))
    for idx in itertools.product(*[range(n) for n in shape]):
        cells2 = sum((i - s) ** 2 for i, s in zip(idx, seed))
        if cells2 <= radius * radius + 1e-12:
            dist = math.sqrt(sum(((i - s) * h) ** 2 for i, s, h in zip(idx, seed, spacing)))
            value[idx] = 0.5 * (cost[nearest] + cost[idx]) * dist
            frozen[idx] = True
            heapq.heappush(heap, (value[idx], idx))

    def neighbour(idx, k, step):
        j = list(idx)
        j[k] += step
        return tuple(j) if 0 <= j[k] < shape[k] else None

    def acc(j):
        return value[j] if j is not None and accepted[j] else math.inf

    while heap:
        key, i = heapq.heappop(heap)
        if accepted[i] or key > value[i]:
            continue
        if order == 2 and not frozen[i]:
            terms, support = [], -math.inf
            for k in range(d):
                v1 = v2 = math.inf
                for step in (-1, 1):
                    j = neighbour(i, k, step)
                    if acc(j) < v1:
                        v1, far = acc(j), acc(neighbour(j, k, step))
                        v2 = far if far <= v1 else math.inf
                if math.isfinite(v1):
                    c = 1 / spacing[k] ** 2
                    terms.append(((4 * v1 - v2) / 3, 2.25 * c) if math.isfinite(v2) else (v1, c))
                    support = max(support, v1)
            u = causal_solve(terms, cost[i] ** 2)
            if math.isfinite(u) and u >= support - 1e-12 * abs(u):
                value[i] = u
        accepted[i] = True
        for k in range(d):
            for step in (-1, 1):
                j = neighbour(i, k, step)
                if j is None or accepted[j] or frozen[j]:
                    continue
                terms = [(min(acc(neighbour(j, a, -1)), acc(neighbour(j, a, 1))), 1 / spacing[a] ** 2) for a in range(d)]
                u = causal_solve(terms, cost[j] ** 2)
                if u < value[j]:
                    value[j] = u
                    heapq.heappush(heap, (u, j))
    return value


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("shape, spacing, seed", [
    ((23, 31), (1.0, 1.0), (11.3, 14.6)),
    ((19, 27), (0.7, 1.3), (2.2, 25.1)),
    ((9, 11, 13), (1.0, 0.8, 1.2), (4.4, 5.1, 6.7)),
])
def test_equals_textbook_fast_marching_on_random_costs(shape, spacing, seed, order):
    rng = np.random.default_rng(sum(shape))
    cost = np.exp(0.6 * rng.normal(size=shape))
    ours = gd.grid.distance([seed], shape, spacing, cost=cost, order=order)
    ref = reference_march(shape, spacing, cost, seed, order)
    assert np.all(np.isfinite(ours))
    np.testing.assert_allclose(ours, ref, rtol=1e-12, atol=1e-12)
