"""The exact solver's two-thread full sweep: the same distances, labels and paths as one thread."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import geodesia as gd
from conftest import shared_mesh_path, two_components
from test_exact import saddle


def both(mesh, sources):
    """(one-thread, two-thread) propagation results and solvers."""
    one, two = gd.ExactSolver(mesh, threads=1), gd.ExactSolver(mesh, threads=2)
    r1, r2 = one.propagate(sources), two.propagate(sources)
    assert (one.last_threads, two.last_threads) == (1, 2)
    return r1, r2, one, two


@pytest.mark.parametrize("make", [
    lambda: gd.examples.plane_grid(30, 30, jitter=0.4, seed=2), lambda: gd.examples.obtuse_plane(31, 40),
    lambda: gd.examples.cylinder(48, 14), lambda: gd.examples.cone(48, 12), lambda: gd.examples.plane_with_hole(36)])
def test_two_threads_are_exact_on_developable_meshes(make):
    m = make()
    solver = gd.ExactSolver(m, threads=2)
    for s in (0, m.n_vertices // 2, m.n_vertices - 1):
        truth = m.analytic_distance(s)
        np.testing.assert_allclose(solver.distance(s), truth, rtol=1e-12, atol=1e-12 * truth.max())
        assert solver.last_threads == 2


@pytest.mark.parametrize("make", [lambda: gd.examples.icosphere(4), lambda: gd.examples.torus(60, 30),
                                  lambda: saddle(16)])
def test_two_threads_equal_one_thread_with_labels(make):
    m = make()
    sources = [0, m.n_vertices // 3, gd.SurfacePoint(m.n_faces // 2, [0.2, 0.3, 0.5])]
    r1, r2, _, two = both(m, sources)
    np.testing.assert_allclose(r2.distance, r1.distance, rtol=1e-13, atol=1e-14)
    # Labels may differ only where two sources tie.
    d_each = np.array([gd.ExactSolver(m, threads=1).distance(s) for s in sources])
    differ = r1.nearest_source != r2.nearest_source
    tie = np.abs(d_each[r2.nearest_source, np.arange(m.n_vertices)] - r1.distance) <= 1e-12 * r1.distance.max()
    assert np.all(tie[differ])
    assert two.last_windows > 0


def test_two_threads_leave_other_components_and_unreferenced_vertices_inf():
    base = gd.examples.icosphere(3)
    other = two_components()
    v = np.vstack([base.vertices, other.vertices + [5, 0, 0], [[9, 9, 9]]])
    f = np.vstack([base.faces, other.faces + base.n_vertices])
    m = gd.TriangleMesh(v, f)
    solver = gd.ExactSolver(m, threads=2)
    d = solver.distance(7)
    assert solver.last_threads == 2
    np.testing.assert_allclose(d[:base.n_vertices], gd.ExactSolver(base, threads=1).distance(7), rtol=1e-13)
    assert np.all(np.isinf(d[base.n_vertices:]))


@pytest.mark.parametrize("make", [lambda: gd.examples.icosphere(4), lambda: gd.examples.torus(60, 30),
                                  lambda: gd.examples.plane_with_hole(36)])
def test_paths_after_a_two_thread_sweep_have_the_exact_length(make):
    m = make()
    solver = gd.ExactSolver(m, threads=2)
    d = solver.distance(3)
    for target in np.random.default_rng(0).choice(m.n_vertices, 25, replace=False):
        if d[target] > 0:
            assert solver.path_to(int(target)).length == pytest.approx(d[target], rel=1e-10)


@pytest.mark.parametrize("name", ["spot.obj", "fandisk.obj", "face.obj"])
def test_two_threads_equal_one_thread_on_shared_meshes(name):
    m = gd.load(shared_mesh_path(name))
    r1, r2, one, two = both(m, [0])
    finite = np.isfinite(r1.distance)
    assert np.array_equal(finite, np.isfinite(r2.distance))
    np.testing.assert_allclose(r2.distance[finite], r1.distance[finite], rtol=1e-12, atol=1e-12 * r1.distance[finite].max())
    # The windows the threads cannot prune for each other (the cut between their wedges) are few:
    # 1-2.5 % on a quiet machine. Which ones depends on timing — with four processes on two cores
    # a descheduled thread let the other add 10-16 % — so the fewest of up to three sweeps counts.
    fewest = two.last_windows
    for _ in range(2):
        if fewest <= 1.1 * one.last_windows:
            break
        two.distance(0)
        fewest = min(fewest, two.last_windows)
    assert fewest <= 1.1 * one.last_windows
    for target in np.random.default_rng(1).choice(m.n_vertices, 10, replace=False):
        if 0 < r2.distance[target] < np.inf:
            assert two.path_to(int(target)).length == pytest.approx(r2.distance[target], rel=1e-9)


def test_local_queries_take_one_thread_and_stay_right():
    m = gd.examples.icosphere(4)
    one, two = gd.ExactSolver(m, threads=1), gd.ExactSolver(m, threads=2)
    np.testing.assert_array_equal(two.distance(5, max_distance=0.8), one.distance(5, max_distance=0.8))
    assert two.last_threads == 1
    np.testing.assert_array_equal(two.distance(5, targets=[700])[700], one.distance(5, targets=[700])[700])
    assert two.last_threads == 1



@pytest.mark.parametrize("eps", [1e-2, 1e-3])
def test_the_approximate_mode_on_two_threads_keeps_its_bound(eps):
    for m in (gd.examples.icosphere(4), gd.examples.torus(60, 30), gd.examples.plane_with_hole(36)):
        exact = gd.ExactSolver(m, threads=1).distance(2)
        fast = gd.ExactSolver(m, epsilon=eps, threads=2)
        d = fast.distance(2)
        assert fast.last_threads == 2 and fast.last_merges > 0
        ok = exact > 0
        assert np.max(np.abs(d[ok] - exact[ok]) / exact[ok]) <= eps
        assert d[2] == 0


def test_a_failing_thread_raises_for_both_and_never_hangs():
    m = gd.examples.icosphere(4)
    with pytest.raises(gd.SolverError, match="window limit"):
        gd.ExactSolver(m, threads=2, max_windows=200).distance(0)
    with pytest.raises(gd.InputError):
        gd.ExactSolver(m, threads=2).distance(m.n_vertices)  # validated before any thread starts


def test_two_python_threads_each_running_a_two_thread_sweep():
    m = gd.examples.torus(60, 30)
    expected = {s: gd.ExactSolver(m, threads=1).distance(s) for s in (0, 500)}
    got = {}

    def work(s):
        got[s] = gd.ExactSolver(m, threads=2).distance(s)

    workers = [threading.Thread(target=work, args=(s,)) for s in expected]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    for s, d in expected.items():
        np.testing.assert_allclose(got[s], d, rtol=1e-13)


def test_thread_count_default_and_validation():
    small, large = gd.examples.icosphere(2), gd.examples.icosphere(5)
    assert gd.ExactSolver(small).threads == 1
    assert gd.ExactSolver(large).threads in (1, 2)  # 2 where this process may use two cores
    for bad in (0, 3, True, "2", 1.5):
        with pytest.raises(gd.InputError, match="threads"):
            gd.ExactSolver(small, threads=bad)
