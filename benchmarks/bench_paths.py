"""Geodesic paths: FlipOut vs potpourri3d's EdgeFlipGeodesicSolver, and path correction, same run.

Source = PEERS.md's vertex, target = the farthest vertex (exact distance). Both FlipOut solvers
start from the Dijkstra path (same isotopy class, so equal lengths); ratios are ours / theirs
(medians, run alternately). Also the lengths / exact of the other starts and of the
Martínez–Velho–Carvalho correction of the fast-marching path.

    python benchmarks/bench_paths.py [meshes...]
    python benchmarks/bench_paths.py --smoke
"""

from __future__ import annotations

import argparse

import numpy as np

import geodesia as gd
from _common import clock, default_source, load_quietly, machine, mesh_paths, peers_accept, timed_pair


def bench(name, mesh, repeat):
    import potpourri3d as pp3d

    s = default_source(mesh)
    d = gd.ExactSolver(mesh).distance(s)
    t = int(np.argmax(np.where(np.isfinite(d), d, -1)))
    t_build, t_build_pp, ours, theirs = timed_pair(
        lambda: gd.FlipGeodesicSolver(mesh),
        lambda: pp3d.EdgeFlipGeodesicSolver(np.asarray(mesh.vertices), np.asarray(mesh.faces)), 3)
    t_q, t_q_pp, path, pts = timed_pair(lambda: ours.path(s, t), lambda: theirs.find_geodesic_path(s, t), repeat)
    pp_len = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    t_fm, fm_start = clock(lambda: ours.path(s, t, start="fast_marching"))
    t_glob, glob = clock(lambda: gd.geodesic_path(mesh, s, t, method="flip"))
    t_corr, corr = clock(lambda: gd.geodesic_path(mesh, s, t, method="correction"))
    print(f"{name:20s} {mesh.n_faces:7d} F  flip build ours/pp3d {t_build / t_build_pp:.2f}, query ours/pp3d "
          f"{t_q / t_q_pp:.2f} ({t_q * 1e3:.1f} ms); len/exact ours {path.length / d[t]:.5f} pp3d {pp_len / d[t]:.5f}; "
          f"start=fast_marching {fm_start.length / d[t]:.5f} ({t_fm / t_q_pp:.1f}x pp3d query), "
          f"method='flip' (exact start) {glob.length / d[t]:.6f} ({t_glob / t_q_pp:.1f}x), "
          f"correction(fast_marching) {corr.length / d[t]:.5f} ({t_corr / t_q_pp:.1f}x)")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("meshes", nargs="*")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args()
    print(machine())
    if args.smoke:
        bench("torus(64, 32)", gd.examples.torus(64, 32), 3)
        return
    for path in mesh_paths(args.meshes):
        mesh = load_quietly(path)
        if not peers_accept(mesh):
            print(f"{path.name:20s} skipped: potpourri3d refuses it (non-manifold or unreferenced vertices)")
            continue
        bench(path.name, mesh, args.repeat)


if __name__ == "__main__":
    main()
