"""Thread safety and the GIL (two threads beat one on two cores; a shared solver gives the serial
answers), determinism (bit-identical repeats) and permutation equivariance of every method."""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import geodesia as gd
from geodesia.distance import SOLVERS

# Relative agreement expected after renumbering vertices and faces (floating-point order changes;
# the ADMM solver stops at its own tolerance). On a generic mesh: with exact ties (a perfectly
# symmetric icosphere) virtual-source propagation picks among equal arrivals by index order and
# may differ by up to ~1 %.
PERMUTATION_RTOL = {"graph": 1e-12, "fast_marching": 1e-12, "virtual_source": 1e-12, "exact": 1e-9,
                    "heat": 1e-10, "regularized": 1e-5}


@pytest.mark.parametrize("method", sorted(SOLVERS))
def test_repeat_is_bit_identical_and_permutation_equivariant(method):
    assert set(PERMUTATION_RTOL) == set(SOLVERS)  # a new method needs its tolerance here
    base = gd.examples.icosphere(2)
    rng = np.random.default_rng(1)
    mesh = gd.TriangleMesh(base.vertices * (1 + 0.05 * rng.random((base.n_vertices, 1))), base.faces)
    solver = SOLVERS[method](mesh)
    a, b = solver.distance(3), solver.distance(3)
    np.testing.assert_array_equal(a, b)
    perm = rng.permutation(mesh.n_vertices)  # new vertex i is old vertex perm[i]
    inverse = np.argsort(perm)
    faces = inverse[mesh.faces][rng.permutation(mesh.n_faces)]
    shuffled = gd.TriangleMesh(mesh.vertices[perm], faces)
    c = SOLVERS[method](shuffled).distance(int(inverse[3]))
    np.testing.assert_allclose(c[inverse], a, rtol=PERMUTATION_RTOL[method], atol=1e-12)


def _timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores")
def test_two_threads_run_in_parallel():
    mesh = gd.examples.icosphere(5)
    # One thread each (a full sweep on this mesh would take two by default, both cores already).
    solvers = [gd.ExactSolver(mesh, threads=1), gd.ExactSolver(mesh, threads=1)]
    serial = [s.distance(v) for s, v in zip(solvers, (0, 7))]

    def run_serial():
        for s, v in zip(solvers, (0, 7)):
            s.distance(v)

    def run_threads():
        with ThreadPoolExecutor(2) as pool:
            return list(pool.map(lambda sv: sv[0].distance(sv[1]), zip(solvers, (0, 7))))

    threaded = run_threads()
    for x, y in zip(serial, threaded):
        np.testing.assert_array_equal(x, y)
    # The GIL is released in C++: two queries on two threads take clearly less than twice one
    # (held, the speed-up would be 1.0; a shared machine's second core gives 1.3-2.0 here).
    best = max(_timed(run_serial) / _timed(run_threads) for _ in range(5))
    assert best > 1.3, f"speed-up {best:.2f}"


@pytest.mark.parametrize("method", ["graph", "fast_marching", "virtual_source", "exact", "heat"])
def test_one_shared_solver_in_many_threads(method):
    mesh = gd.examples.icosphere(3)
    solver = SOLVERS[method](mesh)
    sources = list(range(0, 60, 5))
    serial = [solver.distance(s) for s in sources]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(solver.distance, sources))
    for x, y in zip(serial, threaded):
        np.testing.assert_array_equal(x, y)


def test_limits_fail_fast_with_an_estimate(monkeypatch):
    t0 = time.perf_counter()
    with pytest.raises(gd.InputError, match="GiB"):
        gd.grid.distance([(0, 0)], shape=(300_000, 300_000))  # 3.6 TB of state
    mesh = gd.examples.icosphere(3)
    import geodesia._memory as memory

    monkeypatch.setattr(memory, "available_bytes", lambda: 10_000)  # pretend memory is nearly full
    with pytest.raises(gd.InputError, match="out="):
        gd.pairwise_distances(mesh)
    assert time.perf_counter() - t0 < 2.0  # nothing was allocated or computed first
    # Sparse results and bounded queries are not refused: they only hold what they reach.
    D = gd.pairwise_distances(mesh, [0, 1], max_distance=0.2)
    assert D.nnz < 2 * mesh.n_vertices


@pytest.mark.parametrize("method", sorted(SOLVERS))
def test_max_distance_and_targets_are_honoured(method):
    """Wherever a method offers max_distance or targets (its query signature says so)."""
    import inspect

    offered = set(inspect.signature(SOLVERS[method].distance).parameters)
    if not offered & {"max_distance", "targets"}:
        pytest.skip(f"{method} offers neither max_distance nor targets")
    mesh = gd.examples.icosphere(3)
    solver = SOLVERS[method](mesh)
    full = solver.distance(0)
    if "max_distance" in offered:
        near = solver.distance(0, max_distance=0.5)
        assert np.all(np.isinf(near[full > 0.5 * (1 + 1e-6)]))
        np.testing.assert_allclose(near[full <= 0.45], full[full <= 0.45], rtol=1e-9)
    if "targets" in offered:
        stopped = solver.distance(0, targets=[10, 20])
        assert np.isfinite(stopped[[10, 20]]).all()
        assert np.isinf(stopped[int(np.argmax(full))])
