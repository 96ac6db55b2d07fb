"""Riemannian 2D marching with its stencils built ring by ring beside the front.

On large 2D grids with a varying metric the set-up runs on a second thread, ring by ring around
the seeds, while the front marches (`RingStencils2D` in core/grid_stencils.h); irregular nodes'
reachers are then found by scanning around them instead of from reverse lists. None of that may
change a value: every case here is compared bit for bit with the whole set-up run first
(`rings=False`), and the core reports which way it ran.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from geodesia import _core


def core(H, seeds, labels=None, mask=None, max_distance=math.inf, targets=(), spacing=None, seed_radius=3.0, **kw):
    shape = H.shape[:2]
    seeds = np.asarray(seeds, float).reshape(-1, 2)
    labels = np.arange(len(seeds), dtype=np.int32) if labels is None else np.asarray(labels, np.int32)
    return _core.anisotropic_grid_fast_marching(
        np.array(shape, np.int64), np.ones(2) if spacing is None else np.asarray(spacing, float), seeds, labels,
        np.ascontiguousarray(H, float).ravel(),
        np.zeros(0, np.uint8) if mask is None else np.ascontiguousarray(mask, np.uint8).ravel(),
        float(seed_radius), float(max_distance), np.asarray(targets, np.int64), **kw)


def rotation_field(shape, kappa, turns=1.5):
    """Eigenvalues 1 and kappa along a direction turning across the grid: stencils change
    everywhere (many irregular nodes), offsets up to about √kappa."""
    i, j = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    theta = turns * math.pi * (i / shape[0] + 0.6 * j / shape[1])
    c, s = np.cos(theta), np.sin(theta)
    H = np.empty(tuple(shape) + (2, 2))
    H[..., 0, 0] = c * c + kappa * s * s
    H[..., 1, 1] = s * s + kappa * c * c
    H[..., 0, 1] = H[..., 1, 0] = (1 - kappa) * c * s
    return H


def shear_field(shape, a=0.6):
    """The pull-back of the Euclidean metric by (x0, x1 + a sin x0): smooth, mostly regular."""
    x0 = np.arange(shape[0])[:, None] * 8.0 / shape[0] + np.zeros(shape[1])
    J = np.broadcast_to(np.eye(2), tuple(shape) + (2, 2)).copy()
    J[..., 1, 0] = a * np.cos(x0)
    return np.einsum("...ki,...kj->...ij", J, J)


def piecewise_field(shape):
    """Two anisotropic blocks meeting along a column: a seam of irregular nodes."""
    H = np.empty(tuple(shape) + (2, 2))
    H[:, : shape[1] // 2] = [[5.0, 2.0], [2.0, 1.0]]
    H[:, shape[1] // 2:] = [[1.0, -0.8], [-0.8, 3.0]]
    return H


def assert_same(with_rings, without, in_rings=True):
    assert with_rings[4] is in_rings
    assert without[4] is False
    np.testing.assert_array_equal(with_rings[0], without[0])
    np.testing.assert_array_equal(with_rings[1], without[1])
    assert with_rings[2] == without[2]
    # The longest offset: over the stencils built, which with rings are all of them once the
    # front has accepted every node (the outermost ring waits for the last group); a front
    # stopped early (targets, max_distance, nothing seeded) may leave rings unbuilt.
    if with_rings[2] == with_rings[0].size or not in_rings:
        assert with_rings[3] == without[3]
    else:
        assert with_rings[3] <= without[3]


CASES = {
    "shear, off-centre seed, unequal spacing": (shear_field((256, 200)), [(101.3, 77.6)], dict(spacing=(0.03, 0.04))),
    "piecewise, seed near the seam": (piecewise_field((190, 180)), [(95.0, 88.5)], {}),
    "turning, kappa 30": (rotation_field((200, 210), 30.0), [(60.2, 140.7)], {}),
    "turning, seed in a corner": (rotation_field((220, 190), 12.0), [(0.2, 189.4)], {}),
    "two close seeds with labels": (rotation_field((200, 200), 8.0), [(90.0, 90.0), (97.5, 104.0)], {}),
    "point seeds (no seed ball)": (piecewise_field((182, 182)), [(60.0, 100.0)], dict(seed_radius=0.0)),
}


def test_a_front_with_nothing_seeded_stops_the_rings():
    # seed_radius 0 and a seed between nodes: no node is seeded, the front stops at once.
    H = rotation_field((200, 200), 8.0)
    r = core(H, [(100.3, 99.6)], seed_radius=0.0)
    assert r[4] is True and r[2] == 0 and np.all(np.isinf(r[0])) and np.all(r[1] == -1)
    assert_same(r, core(H, [(100.3, 99.6)], seed_radius=0.0, rings=False))


@pytest.mark.parametrize("name", list(CASES))
def test_rings_give_the_whole_set_ups_answers(name):
    H, seeds, kw = CASES[name]
    assert_same(core(H, seeds, **kw), core(H, seeds, rings=False, **kw))


def test_rings_stop_with_the_front_at_targets_and_max_distance():
    H = rotation_field((240, 230), 20.0)
    seed = [(120.0, 115.0)]
    n = H.shape[0] * H.shape[1]
    for kw in (dict(targets=[121 * 230 + 119]), dict(targets=[0, n - 1]), dict(max_distance=25.0)):
        with_rings, without = core(H, seed, **kw), core(H, seed, rings=False, **kw)
        assert_same(with_rings, without)
        assert with_rings[2] < n or "max_distance" not in kw


def test_an_offset_past_the_bound_falls_back_to_the_whole_set_up():
    # The bound is proven (offsets ≤ √(2κ)); forcing it to 1 on offsets of 3-5 exercises the
    # guard: the front stops, and the march runs again after the whole set-up.
    H = rotation_field((200, 200), 30.0)
    seed = [(100.0, 100.0)]
    forced = core(H, seed, ring_offset_bound=1)
    assert forced[3] > 1
    assert_same(forced, core(H, seed, rings=False), in_rings=False)


@pytest.mark.parametrize("why", ["strong anisotropy", "mask", "spread seeds", "small grid"])
def test_rings_are_left_out_where_they_do_not_pay(why):
    H, seeds, kw = rotation_field((200, 200), 8.0), [(100.0, 100.0)], {}
    if why == "strong anisotropy":  # offsets up to ~√400: the front would wait on the rings
        H = rotation_field((200, 200), 400.0)
    elif why == "mask":
        mask = np.zeros((200, 200), np.uint8)
        mask[50:150, 120] = 1
        kw = dict(mask=mask)
    elif why == "spread seeds":
        seeds = [(5.0, 5.0), (190.0, 195.0)]
    else:
        H = rotation_field((150, 150), 8.0)
    assert_same(core(H, seeds, **kw), core(H, seeds, rings=False, **kw), in_rings=False)


@pytest.mark.parametrize("node", [(100, 100), (101, 99), (199, 3)])
def test_a_bad_tensor_met_by_the_rings_raises(node):
    # The Python boundary refuses it first; the core, called directly, must raise too. An
    # asymmetric tensor passes the rings' condition-number pass (it reads one off-diagonal) and
    # fails where the ring builder decomposes it, on its own thread: the error reaches the
    # caller, wherever the front is then. (An indefinite one makes the bound infinite: no rings.)
    H = rotation_field((200, 200), 8.0)
    H[node] = [[1.0, 0.3], [0.1, 1.0]]
    with pytest.raises(ValueError, match=f"node {node[0] * 200 + node[1]} is not symmetric"):
        core(H, [(100.0, 100.0)])
    H[node] = [[1.0, 0.0], [0.0, -1.0]]
    with pytest.raises(ValueError, match="not positive definite"):
        core(H, [(100.0, 100.0)])


@pytest.mark.parametrize("seed", range(8))
def test_rings_on_random_fields(seed):
    """Random shapes, fields (turning, blocks of random tensors, noisy), one to three close
    seeds, seed balls, spacings, sometimes max_distance or targets: the same answers, in rings."""
    rng = np.random.default_rng(100 + seed)
    n0 = int(rng.integers(100, 300))
    n1 = int(math.ceil(33000 / n0)) + int(rng.integers(0, 80))
    kind = seed % 3
    if kind == 0:
        H = rotation_field((n0, n1), float(rng.uniform(1, 25)), turns=float(rng.uniform(0, 4)))
    elif kind == 1:
        H = np.empty((n0, n1, 2, 2))
        b = int(rng.integers(3, 40))
        for i in range(0, n0, b):
            for j in range(0, n1, b):
                th = rng.uniform(0, math.pi)
                R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
                H[i:i + b, j:j + b] = R @ np.diag([1.0, rng.uniform(1, 20)]) @ R.T * rng.uniform(0.5, 2)
    else:
        A = np.eye(2) + 0.2 * rng.normal(size=(n0, n1, 2, 2))
        H = np.einsum("...ij,...kj->...ik", A, A) + 0.2 * np.eye(2)
    centre = rng.uniform([0, 0], [n0 - 1, n1 - 1])
    seeds = [tuple(np.clip(centre + rng.normal(scale=3, size=2), 0, [n0 - 1, n1 - 1]))
             for _ in range(int(rng.integers(1, 4)))]
    kw = dict(spacing=rng.uniform(0.9, 1.1, size=2), seed_radius=float(rng.choice([0.0, 1.5, 3.0])))
    if seed in (2, 5):
        kw["max_distance"] = float(rng.uniform(20, 80))
    if seed == 6:
        kw["targets"] = [int(t) for t in rng.integers(0, n0 * n1, size=3)]
    assert_same(core(H, seeds, **kw), core(H, seeds, rings=False, **kw))
