"""Regularized distances (ADMM): iterations, time per source against one heat solve, and error
against exact distances (our exact solver), on the shared meshes of ≤ 100k faces.

    python benchmarks/bench_regularized.py [meshes...]
    python benchmarks/bench_regularized.py --smoke
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

import geodesia as gd
from geodesia.distance.regularized import _project
from _common import default_source, load_quietly, machine, mesh_paths, timed, timed_round_robin


def bench(name, mesh, alphas):
    src = default_source(mesh)
    exact = gd.ExactSolver(mesh).distance(src)
    heat = gd.HeatSolver(mesh)
    dh = heat.distance(src)
    t_heat = timed(lambda: heat.distance(src), 15)[0]
    ok = np.isfinite(exact)
    err = lambda d: float(np.mean(np.abs(d[ok] - exact[ok])) / exact[ok].max())  # noqa: E731
    parts = [f"{name:20s} {mesh.n_faces:7d} F  heat solve {t_heat * 1e3:.1f} ms err {err(dh):.2%}"]
    # The per-iteration yardstick: one back-substitution plus the unit-disc projection,
    # timed in turn with each query and its warm start (timed apart, the ratio moved 2x between
    # runs with the machine's speed).
    yard = gd.RegularizedSolver(mesh)
    rhs, grads = np.random.default_rng(0).random(yard._G.shape[1]), yard._G @ dh[yard._active]
    for a in alphas:
        solver = gd.RegularizedSolver(mesh, alpha=a * mesh.diagonal)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gd.GeodesiaWarning)
            d = solver.distance(src)  # also builds the warm start's heat solver
            t, t_warm, t_solve, t_proj = timed_round_robin(
                [lambda: solver.distance(src), lambda: solver._heat_start(src), lambda: yard._factor.solve(rhs),
                 lambda: _project(grads)], 7)
        t_step = t_solve + t_proj
        per_it = (t - t_warm) / solver.last_iterations
        parts.append(f"α={a:g}·diag: {solver.last_iterations} it, {t / t_heat:.0f}× heat, "
                     f"{per_it / t_step:.2f}× (solve+proj)/it, err {err(d):.2%}")
    print("  ".join(parts))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("meshes", nargs="*")
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args()
    print(machine())
    if args.smoke:
        bench("icosphere(3)", gd.examples.icosphere(3), (0.01,))
        return
    for path in mesh_paths(args.meshes):
        mesh = load_quietly(path)
        if mesh.n_faces > 100_000 or not mesh.is_edge_manifold or len(mesh.unreferenced_vertices):
            continue
        bench(path.name, mesh, (0.0, 0.01, 0.05))


if __name__ == "__main__":
    main()
