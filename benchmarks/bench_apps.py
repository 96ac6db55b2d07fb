"""Applications: farthest point sampling, Voronoi diagrams and geodesic remeshing on real meshes.

FPS of 1,000 samples with the local update (propagation bounded by the current covering radius)
against the naive loop (a full propagation per sample), in the same run; the time per sample as
sampling proceeds shows the local update at work. Remeshing to 5 × n vertices: its time, the share
spent in the sampling's distance queries, and the triangle quality. No peer library offers these
in Python.

    python benchmarks/bench_apps.py stanford-bunny.obj macaque_147k.ply
    python benchmarks/bench_apps.py --smoke
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import geodesia as gd
from _common import clock, load_quietly, machine, mesh_paths


def naive_fps(mesh, n, start):
    solver = gd.FastMarchingSolver(mesh)
    dist = solver.distance(start)
    samples = [start]
    referenced = np.asarray(mesh.vertex_components) >= 0
    for _ in range(n - 1):
        unreached = np.flatnonzero(referenced & ~np.isfinite(dist))  # the same rule as the library
        far = int(unreached[0]) if len(unreached) else int(np.argmax(np.where(np.isfinite(dist), dist, -1)))
        dist = np.minimum(dist, solver.distance(far))
        samples.append(far)
    return np.array(samples)


def bench(name, mesh, n):
    start = int(np.flatnonzero(np.asarray(mesh.vertex_components) >= 0)[0])
    t0 = time.perf_counter()
    fps = gd.farthest_point_sampling(mesh, n, start=start)
    t_local = time.perf_counter() - t0
    n_naive = min(n, 100)
    t0 = time.perf_counter()
    naive = naive_fps(mesh, n_naive, start)
    t_naive = (time.perf_counter() - t0) * n / n_naive  # extrapolated: a full sweep costs the same each time
    same = np.array_equal(naive, fps.samples[:n_naive])
    # Per-sample cost as sampling proceeds: the k-th local solve is bounded by radius ε_k.
    solver = gd.FastMarchingSolver(mesh)
    blocks = []
    for k in (1, n // 10, n // 2, n - 1):
        t0 = time.perf_counter()
        solver.distance(int(fps.samples[k]), max_distance=float(fps.radii[k - 1]))
        blocks.append((k, time.perf_counter() - t0))
    t0 = time.perf_counter()
    vd = gd.voronoi(mesh, fps.samples[:100].tolist())
    t_vor = time.perf_counter() - t0
    print(f"{name:20s} {mesh.n_vertices:7d} V  FPS {n}: {t_local:.2f} s (local) vs {t_naive:.2f} s naive "
          f"(ratio {t_local / t_naive:.3f}, same samples: {same}); final radius {fps.radii[-1]:.4g}")
    print(f"{'':20s} per-sample solve: " + ", ".join(f"#{k}: {t * 1e3:.2f} ms" for k, t in blocks)
          + f"; Voronoi of 100 seeds with boundaries: {t_vor:.2f} s ({len(vd.boundaries)} adjacent pairs)")
    t_fps5, _ = clock(lambda: gd.farthest_point_sampling(mesh, 5 * n, start=start))
    t_remesh, remesh = clock(lambda: gd.geodesic_remesh(mesh, 5 * n))
    out = remesh.mesh
    print(f"{'':20s} remesh to {5 * n}: {t_remesh:.2f} s ({t_fps5 / t_remesh:.0%} in the sampling's distance "
          f"queries), {out.n_vertices} V ({remesh.added} added by the topology fixes), chi {out.euler_characteristic} "
          f"= input {mesh.euler_characteristic}, mean smallest angle {np.degrees(out.corner_angles.min(1)).mean():.1f} deg")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("meshes", nargs="*")
    parser.add_argument("-n", type=int, default=1000)
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args()
    print(machine())
    if args.smoke:
        bench("icosphere(4)", gd.examples.icosphere(4), 100)
        return
    for path in mesh_paths(args.meshes or ["stanford-bunny.obj", "macaque_147k.ply"]):
        mesh = load_quietly(path)
        bench(path.name, mesh, args.n)


if __name__ == "__main__":
    main()
