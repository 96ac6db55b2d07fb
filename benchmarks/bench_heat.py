"""Heat method: geodesia vs potpourri3d and libigl on the same meshes, same run.

Per mesh: precompute, one solve, a 100-source batch (ours: one multi-RHS `distance_batch`; theirs:
100 solves), and mean / max error against exact distances (pygeodesic, Kirsanov's MMP) relative to
the largest distance, as in Table 1 of Crane et al. 2013. Medians of alternating runs.

    python benchmarks/bench_heat.py                     # every manifold mesh in ../shared/meshes
    python benchmarks/bench_heat.py nefertiti.obj
    python benchmarks/bench_heat.py --smoke             # a small built-in mesh (CI)
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import geodesia as gd
from _common import default_source, load_quietly, machine, mesh_paths, timed_pair


def exact_reference(v, f, src):
    """pygeodesic's exact distances, or None (it segfaults on non-manifold or misoriented meshes)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        m = gd.TriangleMesh(v, f)
    if not (m.is_edge_manifold and m.is_consistently_oriented):
        return None
    try:
        import pygeodesic.geodesic as geodesic
    except ImportError:
        return None
    try:
        algo = geodesic.PyGeodesicAlgorithmExact(v, f)
        d, _ = algo.geodesicDistances(np.array([src]), None)
    except (OverflowError, RuntimeError, ValueError) as exc:  # e.g. OverflowError on ogre.obj (numpy 2.4)
        print(f"  pygeodesic failed ({type(exc).__name__}: {exc}); no exact reference")
        return None
    d = np.asarray(d, dtype=float)
    d[d > 1e30] = np.inf
    return d


def errors(d, truth):
    if truth is None:
        return float("nan"), float("nan")
    ok = np.isfinite(truth) & np.isfinite(d)
    if not ok.any():
        return float("nan"), float("nan")
    e = np.abs(d[ok] - truth[ok]) / truth[ok].max()
    return float(e.mean()), float(e.max())


def clean(mesh: gd.TriangleMesh):
    """Peers fail on unreferenced vertices: give them the referenced part (same geometry)."""
    used = np.flatnonzero(np.asarray(mesh.vertex_components) >= 0)
    remap = np.full(mesh.n_vertices, -1)
    remap[used] = np.arange(len(used))
    return np.ascontiguousarray(mesh.vertices[used]), np.ascontiguousarray(remap[mesh.faces].astype(np.int64))


def bench(name, mesh, repeat, n_batch, backend="auto"):
    import potpourri3d as pp3d

    v, f = clean(mesh)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        mesh = gd.TriangleMesh(v, f)
    src = default_source(mesh)
    rng = np.random.default_rng(0)
    batch = [int(x) for x in rng.integers(0, mesh.n_vertices, n_batch)]
    rows = []
    t_pre_ours, t_pre_pp, ours, theirs = timed_pair(lambda: gd.HeatSolver(mesh, backend=backend), lambda: pp3d.MeshHeatMethodDistanceSolver(v, f), repeat)
    t_solve_ours, t_solve_pp, d_ours, d_pp = timed_pair(lambda: ours.distance(src), lambda: theirs.compute_distance(src), 3 * repeat)
    t0 = time.perf_counter()
    ours.distance_batch(batch)
    t_batch_ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    for s in batch:
        theirs.compute_distance(s)
    t_batch_pp = time.perf_counter() - t0
    truth = exact_reference(v, f, src)
    rows.append(("geodesia", ours.backend, t_pre_ours, t_solve_ours, t_batch_ours, *errors(d_ours, truth)))
    rows.append(("potpourri3d", "", t_pre_pp, t_solve_pp, t_batch_pp, *errors(d_pp, truth)))
    try:
        import igl

        def igl_pre():
            data = igl.HeatGeodesicsData()
            igl.heat_geodesics_precompute(v, f.astype(np.int64), data)  # libigl's default t = h²
            return data

        t_pre_igl, _, data, _ = timed_pair(igl_pre, lambda: None, repeat)
        t_solve_igl, _, d_igl, _ = timed_pair(lambda: igl.heat_geodesics_solve(data, np.array([src], np.int64)),
                                              lambda: None, 3 * repeat)
        rows.append(("libigl", "", t_pre_igl, t_solve_igl, float("nan"), *errors(np.asarray(d_igl, float), truth)))
    except Exception as exc:  # noqa: BLE001 - libigl raises on some meshes; report and go on
        rows.append((f"libigl ({type(exc).__name__})", "", np.nan, np.nan, np.nan, np.nan, np.nan))
    print(f"\n{name}: {mesh.n_vertices} vertices, {mesh.n_faces} faces")
    print(f"  {'library':22s} {'backend':9s} {'precompute':>10s} {'solve':>9s} {'batch':>8s} {'meanE':>7s} {'maxE':>7s}")
    for lib, be, pre, sol, bat, me, mx in rows:
        print(f"  {lib:22s} {be:9s} {pre:10.4f} {sol:9.5f} {bat:8.3f} {me:7.2%} {mx:7.2%}")
    print(f"  ratios ours/potpourri3d: precompute {t_pre_ours / t_pre_pp:.2f}, solve {t_solve_ours / t_solve_pp:.2f}, "
          f"{n_batch}-source batch {t_batch_ours / t_batch_pp:.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("meshes", nargs="*")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--batch", type=int, default=100)
    parser.add_argument("--smoke", action="store_true")
    parser.add_argument("--backend", default="auto", help="our factorisation backend (default: HeatSolver's auto)")
    args = parser.parse_args()
    print(machine(), "| backends:", ", ".join(gd.linalg.available_backends()), "| ours:", args.backend)
    if args.smoke:
        bench("icosphere(4)", gd.examples.icosphere(4), 1, 10)
        return
    for path in mesh_paths(args.meshes):
        mesh = load_quietly(path)
        if not mesh.is_manifold:  # potpourri3d and libigl need manifold input; ours is tested in tests/
            print(f"\n{path.name}: skipped (non-manifold: the peers cannot run)")
            continue
        bench(path.name, mesh, args.repeat, args.batch, args.backend)


if __name__ == "__main__":
    main()
