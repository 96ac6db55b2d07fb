"""Riemannian grid Fast Marching against a plain implementation of the same Selling scheme.

The C++ marcher is tuned (incremental causal sums per front node, deferred pushes, reverse
stencils only for nodes whose neighbourhood mixes stencils, the rest reached through their own
stencil reversed); none of that may change a value. The reference below accepts the smallest
tentative node and recomputes every node that has it among its ± offsets from all of that
node's accepted supports, with reverse stencils built by brute force.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections import defaultdict

import numpy as np
import pytest

import geodesia as gd
from geodesia import _core
from test_grid_reference import causal_solve


def reference_riemannian(H: np.ndarray, seed: tuple) -> np.ndarray:
    shape = H.shape[: H.ndim - 2]
    nodes = list(itertools.product(*[range(n) for n in shape]))

    def shifted(x, e, s):
        j = tuple(xi + s * ei for xi, ei in zip(x, e))
        return j if all(0 <= ji < n for ji, n in zip(j, shape)) else None

    stencil = {}
    for x in nodes:
        w, e = _core.selling(np.linalg.inv(H[x]))
        stencil[x] = [(wk, tuple(int(c) for c in ek)) for wk, ek in zip(w, e) if wk > 0]
    reaching = defaultdict(list)  # y -> the nodes with y among their ± offsets
    for x in nodes:
        for _, e in stencil[x]:
            for s in (-1, 1):
                y = shifted(x, e, s)
                if y is not None:
                    reaching[y].append(x)
    value = np.full(shape, math.inf)
    accepted = np.zeros(shape, bool)
    value[seed] = 0.0
    heap = [(0.0, seed)]
    while heap:
        u, y = heapq.heappop(heap)
        if accepted[y] or u > value[y]:
            continue
        accepted[y] = True
        for x in reaching[y]:
            if accepted[x]:
                continue
            terms = []
            for w, e in stencil[x]:
                supports = [value[j] for s in (-1, 1) if (j := shifted(x, e, s)) is not None and accepted[j]]
                if supports:
                    terms.append((min(supports), w))
            u_x = causal_solve(terms, 1.0)
            if u_x < value[x]:
                value[x] = u_x
                heapq.heappush(heap, (u_x, x))
    return value


def rotated(angle: float, a: float, b: float, dim: int) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    R = np.eye(dim)
    R[:2, :2] = [[c, -s], [s, c]]
    return R @ np.diag([a, b] + [2.0] * (dim - 2)) @ R.T


def piecewise(shape, split_axis: int) -> np.ndarray:
    """Two anisotropic metrics with different stencils, meeting along a plane: regular nodes on
    either side, irregular ones along the seam."""
    dim = len(shape)
    H = np.empty(tuple(shape) + (dim, dim))
    first = np.arange(shape[split_axis]) < shape[split_axis] // 2
    index = [slice(None)] * dim
    index[split_axis] = first
    H[...] = rotated(0.5, 1.0, 9.0, dim)
    H[tuple(index)] = rotated(-0.7, 6.0, 1.0, dim)
    return H


def random_field(shape, seed: int = 0) -> np.ndarray:
    """A different stencil at almost every node: all irregular."""
    dim = len(shape)
    A = np.random.default_rng(seed).normal(size=tuple(shape) + (dim, dim))
    return np.einsum("...ij,...kj->...ik", A, A) + 0.1 * np.eye(dim)


@pytest.mark.parametrize("H, seed", [
    (piecewise((24, 26), 1), (7, 5)),
    (piecewise((25, 22), 0), (20, 11)),
    (random_field((16, 18)), (8, 9)),
    (piecewise((9, 10, 8), 0), (2, 5, 4)),
    (random_field((7, 8, 6), 1), (3, 4, 2)),
    # 33,124 nodes: the set-up runs on two threads, and the seam lies on the rows where their
    # halves meet (differing neighbour pairs across the halves are found after the join).
    (piecewise((182, 182), 0), (60, 100)),
])
def test_riemannian_marching_equals_the_plain_scheme(H, seed):
    ref = reference_riemannian(H, seed)
    r = gd.grid.propagate([seed], H.shape[: H.ndim - 2], metric=H, seed_radius=0.0)
    assert r.accepted == ref.size
    np.testing.assert_allclose(r.distance, ref, rtol=1e-11, atol=1e-13)
