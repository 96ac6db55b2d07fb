"""Distance matrices and many-mesh batches on a real dask LocalCluster of two worker processes."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as gd

distributed = pytest.importorskip("distributed")
zarr = pytest.importorskip("zarr")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


def test_zarr_result_equals_in_process_and_resumes(client, tmp_path):
    mesh = gd.examples.icosphere(3)
    expected = gd.pairwise_distances(mesh, method="exact")
    store = str(tmp_path / "D.zarr")
    z = gd.pairwise_distances(mesh, method="exact", out=store, chunk=100, client=client)
    np.testing.assert_array_equal(np.asarray(z[:]), expected)
    # A job killed after some chunks: their marks and data are gone; the re-run finishes only those.
    z.attrs["done"] = [0, 300, 500]
    z[100:300] = np.nan
    z[600:] = np.nan
    again = gd.pairwise_distances(mesh, method="exact", out=store, chunk=100, client=client)
    np.testing.assert_array_equal(np.asarray(again[:]), expected)
    assert sorted(again.attrs["done"]) == list(range(0, mesh.n_vertices, 100))


def test_dense_heat_and_sparse_match_threads(client):
    mesh = gd.examples.icosphere(3)
    np.testing.assert_array_equal(gd.pairwise_distances(mesh, method="heat", client=client),
                                  gd.pairwise_distances(mesh, method="heat"))
    sparse = gd.pairwise_distances(mesh, [0, 5, 9, 40], method="fast_marching", max_distance=0.6, client=client,
                                   chunk=2)
    dense = gd.pairwise_distances(mesh, [0, 5, 9, 40], method="fast_marching")
    below = dense <= 0.6
    np.testing.assert_array_equal(sparse.toarray()[below], dense[below])
    assert sparse.nnz == below.sum()


def test_batch_reports_a_broken_mesh_and_finishes(client, tmp_path):
    good = []
    for i, m in enumerate([gd.examples.icosphere(2), gd.examples.torus(12, 8)]):
        path = tmp_path / f"mesh{i}.obj"
        gd.save(path, m)
        good.append(path)
    broken = tmp_path / "broken.obj"
    broken.write_text("v 0 0 0\nf 1 2 3\n")
    out = str(tmp_path / "batch.zarr")
    result = gd.batch_distances(good + [broken], sources=[0, 3], method="graph", out=out, client=client)
    assert set(result["errors"]) == {str(broken)}
    for path in good:
        d = result["results"][str(path)]
        np.testing.assert_array_equal(d[0], gd.distance(gd.load(path), 0))
        group = zarr.open_group(out, mode="r")[path.name]
        np.testing.assert_array_equal(np.asarray(group["distance"][:]), d)
        assert group.attrs["sources"] == [0, 3]


def test_cli_batch_and_dask_pairwise(tmp_path, capsys):
    from geodesia.cli import main

    gd.save(tmp_path / "a.obj", gd.examples.icosphere(2))
    (tmp_path / "bad.obj").write_text("v 0 0 0\nf 1 2 3\n")
    assert main(["batch", str(tmp_path), "--sources", "0,1", "--workers", "2", "-o", str(tmp_path / "r.zarr")]) == 0
    text = capsys.readouterr().out
    assert "1 of 2 meshes done" in text and "skipped" in text and "bad.obj" in text
    assert main(["pairwise", str(tmp_path / "a.obj"), "--sources", "0,5", "--dask", "--workers", "2",
                 "-o", str(tmp_path / "D.npy")]) == 0
    np.testing.assert_array_equal(np.load(tmp_path / "D.npy"),
                                  gd.pairwise_distances(gd.load(tmp_path / "a.obj"), [0, 5]))
