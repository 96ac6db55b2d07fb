"""Distance matrices: geodesia's threaded pairwise_distances (1 vs 2 workers) and the same on a
dask LocalCluster (1 vs 2 worker processes, peak memory per worker) against loops over tvb-gdist
(exact) and potpourri3d (heat) on the same sources, in the same run.

    python benchmarks/bench_scale.py [mesh] [-n SOURCES]
    python benchmarks/bench_scale.py fandisk.obj --radius 0.05    # sparse, vs local_gdist_matrix
    python benchmarks/bench_scale.py --smoke
"""

from __future__ import annotations

import argparse

import numpy as np

import geodesia as gd
from _common import MESHES, clock, load_quietly, machine
from bench_heat import clean


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("mesh", nargs="?", default="fandisk.obj")
    parser.add_argument("-n", type=int, default=200)
    parser.add_argument("--methods", default="exact,fast_marching,heat", help="comma-separated")
    parser.add_argument("--smoke", action="store_true")
    parser.add_argument("--radius", type=float, default=0,
                        help="only the sparse exact matrix within this fraction of the bounding-box diagonal "
                             "(ours vs tvb-gdist's local_gdist_matrix)")
    args = parser.parse_args()
    print(machine())
    if args.smoke:
        mesh, n = gd.examples.icosphere(3), 20
    else:
        mesh = load_quietly(MESHES / args.mesh)
        n = args.n
    v, f = clean(mesh)
    mesh = gd.TriangleMesh(v, f)
    if args.radius > 0:
        sparse_bench(mesh, v, f, args.radius)
        return
    sources = np.linspace(0, mesh.n_vertices - 1, n).astype(np.int64)
    print(f"{mesh.n_vertices} vertices, {n} sources x all vertices")
    methods = args.methods.split(",")
    for method in methods:
        t1, D1 = clock(lambda: gd.pairwise_distances(mesh, sources, method=method, workers=1))
        t2, D2 = clock(lambda: gd.pairwise_distances(mesh, sources, method=method, workers=2))
        assert np.array_equal(D1, D2)
        print(f"  {method:14s} 1 worker {t1:7.2f} s, 2 workers {t2:7.2f} s (speed-up {t1 / t2:.2f}), "
              f"{t2 / n * 1e3:.1f} ms per source")
    dask_bench(mesh, sources, methods[0])
    try:
        if "exact" not in methods:
            raise ImportError
        import gdist

        t, _ = clock(lambda: [gdist.compute_gdist(v, f.astype(np.int32), source_indices=np.array([s], np.int32))
                              for s in sources])
        t_ours, _ = clock(lambda: gd.pairwise_distances(mesh, sources, method="exact", workers=2))
        print(f"  exact: ours (2 workers) / tvb-gdist loop = {t_ours / t:.2f}")
    except ImportError:
        pass
    try:
        if "heat" not in methods:
            raise ImportError
        import potpourri3d as pp3d

        def loop():
            solver = pp3d.MeshHeatMethodDistanceSolver(v, f)
            return [solver.compute_distance(int(s)) for s in sources]

        t, _ = clock(loop)
        t_ours, _ = clock(lambda: gd.pairwise_distances(mesh, sources, method="heat"))
        print(f"  heat: ours (one factorisation, batched) / potpourri3d loop = {t_ours / t:.2f}")
    except ImportError:
        pass


def sparse_bench(mesh, v, f, fraction):
    """All pairs within a radius as a sparse matrix: ours (exact, max_distance, threads) against
    tvb-gdist's local_gdist_matrix (Kirsanov's MMP per vertex, stopped at the radius) on the same work."""
    radius = fraction * float(np.linalg.norm(np.ptp(v, axis=0)))
    t1, S1 = clock(lambda: gd.pairwise_distances(mesh, method="exact", max_distance=radius, workers=1))
    t2, S2 = clock(lambda: gd.pairwise_distances(mesh, method="exact", max_distance=radius, workers=2))
    line = (f"  sparse exact within {fraction:g} of the diagonal: {S2.nnz / mesh.n_vertices:.0f} entries per row; "
            f"ours 1 worker {t1:.2f} s, 2 workers {t2:.2f} s (speed-up {t1 / t2:.2f})")
    try:
        import gdist
    except ImportError:
        print(line)
        return
    t_gd, G = clock(lambda: gdist.local_gdist_matrix(v, f.astype(np.int32), max_distance=radius))
    G = G.tocsr()
    # Compare where both hold a distance (ours also keeps the zero diagonal; entries right at the
    # radius may fall on either side of it).
    common = (S2 != 0).multiply(G != 0)
    diff = abs((S2 - G).multiply(common)).max() / radius if common.nnz else float("nan")
    print(f"{line}; tvb-gdist local_gdist_matrix {t_gd:.2f} s: ours (2 workers) / tvb-gdist {t2 / t_gd:.3f}, "
          f"(1 worker) {t1 / t_gd:.3f}; off-diagonal entries ours {S2.nnz - S2.diagonal().size} vs theirs "
          f"{G.nnz}, max |difference| {diff:.1e} of the radius over the {common.nnz} in common")


def dask_bench(mesh, sources, method):
    """Distances on a LocalCluster of 1 and 2 processes, written by the workers into a Zarr store
    (the intended use: no dense blocks travel back; the cluster start is not timed)."""
    try:
        import distributed
    except ImportError:
        return
    import shutil
    import tempfile

    times = {}
    for workers in (1, 2):
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None) as cluster, \
                distributed.Client(cluster) as client:
            gd.pairwise_distances(mesh, sources[:2], method=method, client=client, chunk=1)  # warm the workers
            store = tempfile.mkdtemp(suffix=".zarr")
            shutil.rmtree(store)
            times[workers], _ = clock(lambda: gd.pairwise_distances(mesh, sources, method=method, client=client,
                                                                    chunk=max(1, len(sources) // 16), out=store,
                                                                    dtype=np.float32))
            shutil.rmtree(store, ignore_errors=True)
            peak = max(client.run(_peak_rss_kib).values())
    print(f"  {method} on dask into Zarr (float32): 1 process {times[1]:7.2f} s, 2 processes {times[2]:7.2f} s "
          f"(speed-up {times[1] / times[2]:.2f}); peak memory per worker {peak / 1024:.0f} MiB")


def _peak_rss_kib() -> float:
    """The worker's own peak resident memory. Not getrusage's ru_maxrss: Linux keeps that across
    fork + exec, so a spawned worker reports the *parent's* size at spawn time (this benchmark's
    parent holds two dense 1000 x 147k matrices: the 3.7 GiB once reported here). VmHWM belongs
    to the process's own address space and starts afresh at exec."""
    import resource

    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1])
    except OSError:
        pass
    return float(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)


if __name__ == "__main__":
    main()
