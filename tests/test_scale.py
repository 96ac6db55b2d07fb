"""Distance matrices: dense, sparse with max_distance, symmetrised, and resumable Zarr output."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd


@pytest.fixture
def mesh():
    return gd.examples.torus(16, 8)


@pytest.mark.parametrize("method", ["exact", "graph", "fast_marching", "virtual_source", "heat"])
def test_dense_matrix_matches_single_solves(mesh, method):
    D = gd.pairwise_distances(mesh, method=method, chunk=17, workers=2)
    assert D.shape == (mesh.n_vertices, mesh.n_vertices)
    from geodesia.distance import SOLVERS

    solver = SOLVERS[method](mesh)
    for s in (0, 50, 127):
        np.testing.assert_allclose(D[s], solver.distance(s), rtol=1e-12)


def test_exact_matrix_is_symmetric_and_symmetrize_options(mesh):
    D = gd.pairwise_distances(mesh, method="exact")
    np.testing.assert_allclose(D, D.T, rtol=1e-10)
    F = gd.pairwise_distances(mesh, method="fast_marching", symmetrize="min")
    np.testing.assert_array_equal(F, F.T)
    with pytest.raises(gd.InputError, match="same sources"):
        gd.pairwise_distances(mesh, sources=[0, 1], method="graph", symmetrize="min")


def test_sources_targets_and_sparse_cutoff(mesh):
    sub = gd.pairwise_distances(mesh, sources=[3, 5], targets=[0, 1, 2], method="exact")
    full = gd.pairwise_distances(mesh, method="exact")
    np.testing.assert_allclose(sub, full[np.ix_([3, 5], [0, 1, 2])])
    S = gd.pairwise_distances(mesh, method="exact", max_distance=0.5)
    dense = S.toarray()
    near = full <= 0.5
    np.testing.assert_allclose(dense[near], full[near], rtol=1e-12)
    assert S.nnz == near.sum() and np.all(dense[~near] == 0)
    with pytest.raises(gd.InputError, match="out of range"):
        gd.pairwise_distances(mesh, sources=[10**6])


def test_zarr_output_resumes(mesh, tmp_path):
    pytest.importorskip("zarr")
    store = str(tmp_path / "D.zarr")
    ref = gd.pairwise_distances(mesh, method="exact")
    z = gd.pairwise_distances(mesh, method="exact", out=store, chunk=40)
    np.testing.assert_allclose(z[:], ref)
    assert sorted(z.attrs["done"]) == [0, 40, 80, 120]
    # A "killed" job: forget two chunks and wipe their rows; the re-run redoes only those.
    z.attrs["done"] = [0, 80]
    z[40:80] = np.nan
    z[120:] = np.nan
    z2 = gd.pairwise_distances(mesh, method="exact", out=store, chunk=40)
    np.testing.assert_allclose(z2[:], ref)
    with pytest.raises(gd.InputError, match="holds shape"):
        gd.pairwise_distances(mesh, sources=[0, 1], method="exact", out=store)


def test_default_chunks_keep_every_worker_busy(mesh, monkeypatch):
    # 20 sources on 2 workers: small chunks (not one 64-row chunk that leaves a worker idle).
    import geodesia.scale as scale

    sizes = []
    real = scale.distance_block

    backends = []

    def spy(solver, rows, tgt, limit):
        sizes.append(len(rows))
        backends.append(getattr(solver, "backend", None))
        return real(solver, rows, tgt, limit)

    monkeypatch.setattr(scale, "distance_block", spy)
    D = gd.pairwise_distances(mesh, np.arange(20), method="fast_marching", workers=2)
    assert sorted(sizes) == [2] + [3] * 6 and D.shape == (20, mesh.n_vertices)
    sizes.clear()
    gd.pairwise_distances(mesh, np.arange(20), method="heat", workers=2)
    assert sizes == [20]  # the heat method batches its right-hand sides: one chunk
    # HeatSolver's own choice: with CVXOPT, batches run on geodesia's supernodal solves.
    assert backends[-1] == gd.linalg.available_backends(gd.linalg.FACTOR_FIRST)[0]
    with pytest.raises(gd.InputError, match="chunk"):
        gd.pairwise_distances(mesh, np.arange(20), chunk=0)
