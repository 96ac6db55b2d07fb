"""Exact geodesics: geodesia vs pygeodesic, tvb-gdist and libigl (Kirsanov's MMP) in the same run.

One source to all vertices (PEERS.md's source rule), medians of alternating runs, the largest
relative difference to pygeodesic, windows per face; then the approximate mode (epsilon 1e-2,
1e-3, 1e-4) against pygeodesic's exact sweep and ours, with its measured error.
pygeodesic/gdist/libigl segfault on truck.obj (non-manifold): it is not given to them.

    python benchmarks/bench_exact.py                 # every mesh in ../shared/meshes
    python benchmarks/bench_exact.py --smoke         # a small built-in mesh (CI)
    python benchmarks/bench_exact.py macaque_147k.ply --subdivide 1   # 1.18M faces

Peak memory as in PEERS.md: each solver in a fresh process, its peak resident memory (VmHWM)
minus the resident memory just before it is built (so it includes its own copy of the mesh).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import warnings

# As in PEERS.md: no BLAS threads (their spin-wait after a numpy call takes a core from the
# exact solver's second thread).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import numpy as np  # noqa: E402

import geodesia as gd
from _common import clock, default_source, load_quietly, machine, mesh_paths, timed_pair
from bench_heat import clean


def source_component(mesh, src) -> np.ndarray:
    """The vertices pygeodesic is asked for: on vertices it cannot reach it returns garbage
    indices, which numpy now and then refuses to convert (ogre: OverflowError, depending on what
    the heap held before). The sweep is the same."""
    return np.flatnonzero(mesh.vertex_components == mesh.vertex_components[src]).astype(np.int32)


def bench(name, mesh, repeat, with_libigl=True):
    v, f = clean(mesh)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        mesh = gd.TriangleMesh(v, f)
        if not (mesh.is_edge_manifold and mesh.is_consistently_oriented):
            print(f"{name:20s} skipped: non-manifold (geodesia raises MeshError; the peers segfault)")
            return
        solver = gd.ExactSolver(mesh)
        single = gd.ExactSolver(mesh, threads=1)
    src = default_source(mesh)
    import pygeodesic.geodesic as geodesic

    algo = geodesic.PyGeodesicAlgorithmExact(v, f)
    reach = source_component(mesh, src)

    def run_pyg():
        out = np.full(mesh.n_vertices, np.inf)
        out[reach] = algo.geodesicDistances(np.array([src], np.int32), reach)[0]
        return out
    try:
        t_ours, t_pyg, d_ours, d_pyg = timed_pair(lambda: solver.distance(src), run_pyg, repeat)
    except Exception as exc:  # noqa: BLE001 - report a peer failure and go on
        print(f"{name:20s} pygeodesic failed: {type(exc).__name__}: {exc}")
        return
    finite = np.isfinite(d_pyg) & (d_pyg < 1e30)
    diff = float(np.max(np.abs(d_ours[finite] - d_pyg[finite])) / np.max(d_pyg[finite]))
    parts = [f"{name:20s} {mesh.n_faces:7d} F", f"ours/pygeodesic {t_ours / t_pyg:5.2f}",
             f"(ours {t_ours:.3f} s, {solver.threads} thread(s))", f"max rel diff {diff:.1e}",
             f"windows/face {solver.last_windows / mesh.n_faces:.0f}"]
    if solver.threads > 1:  # the one-thread sweep against the same peer
        t_one, t_pyg1, d_one, _ = timed_pair(lambda: single.distance(src), run_pyg, repeat)
        diff1 = float(np.max(np.abs(d_one[finite] - d_pyg[finite])) / np.max(d_pyg[finite]))
        parts.append(f"1 thread: ours/pygeodesic {t_one / t_pyg1:5.2f} (max rel diff {diff1:.1e})")
    try:
        import gdist

        t_ours2, t_gd, _, d_gd = timed_pair(
            lambda: solver.distance(src),
            lambda: gdist.compute_gdist(v, f.astype(np.int32), source_indices=np.array([src], np.int32)), repeat)
        parts.append(f"ours/gdist {t_ours2 / t_gd:5.2f}")
    except ImportError:
        pass
    try:  # libigl: the same MMP code, tracing a path back per target (PEERS.md: 1.4-19x slower
        import igl  # than pygeodesic), so one run, not alternating repeats
    except ImportError:
        with_libigl = False
    if with_libigl:
        none = np.zeros(0, np.int64)
        t_igl, d_igl = clock(lambda: igl.exact_geodesic(v, f.astype(np.int64), np.array([src], np.int64), none,
                                                         reach.astype(np.int64), none))
        on = finite[reach]
        diff_igl = float(np.max(np.abs(d_igl[on] - d_pyg[reach][on])) / np.max(d_pyg[finite]))
        parts.append(f"ours/libigl {t_ours / t_igl:.3f} (libigl {t_igl:.2f} s, max rel diff to pygeodesic {diff_igl:.0e})")
    # A near pair: pygeodesic sweeps the whole mesh for it unless given a max_distance.
    near = int(np.argsort(np.where(finite, d_pyg, np.inf))[min(50, finite.sum() - 1)])
    t_near, t_near_pyg, _, _ = timed_pair(lambda: solver.distance(src, targets=[near]),
                                          lambda: algo.geodesicDistance(src, near), repeat)
    parts.append(f"near pair ours/pygeodesic {t_near / t_near_pyg:.3f}")
    # The exact path polyline to the farthest vertex (both solvers prebuilt, both stop at the target).
    far = int(np.argmax(np.where(finite, d_pyg, -np.inf)))
    t_path, t_path_pyg, ours_path, (pyg_len, pyg_pts) = timed_pair(
        lambda: (solver.distance(src, targets=[far]), solver.path_to(far))[1],
        lambda: algo.geodesicDistance(far, src), repeat)
    pyg_poly = float(np.linalg.norm(np.diff(np.asarray(pyg_pts), axis=0), axis=1).sum())
    parts.append(f"path ours/pygeodesic {t_path / t_path_pyg:.2f} (length rel err ours "
                 f"{abs(ours_path.length - d_pyg[far]) / d_pyg[far]:.0e}, pygeodesic {abs(pyg_poly - d_pyg[far]) / d_pyg[far]:.0e})")
    print("  ".join(parts))
    # The approximate mode (window merging): speed against pygeodesic's exact sweep and our exact
    # one, with the measured error against the exact distances.
    approx = []
    for eps in (1e-2, 1e-3, 1e-4):
        fast = gd.ExactSolver(mesh, epsilon=eps)
        t_eps, t_pyg_eps, d_eps, _ = timed_pair(lambda: fast.distance(src), run_pyg, repeat)
        ok = np.isfinite(d_ours) & (d_ours > 0)
        err = float(np.max(np.abs(d_eps[ok] - d_ours[ok]) / d_ours[ok]))
        approx.append(f"eps {eps:g}: ours/pygeodesic {t_eps / t_pyg_eps:.2f}, ours/exact {t_eps / t_ours:.2f}, "
                      f"max rel err {err:.1e} ({err / eps:.2f} eps)")
    print(f"{'':20s} approximate: " + "; ".join(approx))


def _resident_kib(field: str) -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith(field + ":"):
                return float(line.split()[1])
    raise OSError(f"no {field} in /proc/self/status")


def memory_child(which: str, path: str, subdivide: str = "0") -> None:
    """One solver's build and sweep in this (fresh) process: prints its peak memory in MiB."""
    v, f = clean(load_quietly(path).subdivided(int(subdivide)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        mesh = gd.TriangleMesh(v, f)
        src = default_source(mesh)
        before = _resident_kib("VmRSS")
        if which == "pygeodesic":
            import pygeodesic.geodesic as geodesic

            geodesic.PyGeodesicAlgorithmExact(v, f).geodesicDistances(np.array([src], np.int32),
                                                                     source_component(mesh, src))
        else:
            gd.ExactSolver(mesh, threads=None if which == "default" else int(which)).distance(src)
    print((_resident_kib("VmHWM") - before) / 1024)


def peak_memory(path, subdivide: int = 0) -> str:
    """Peak MiB of ours (its default threads, and one) and pygeodesic, each in a fresh process."""
    out = {}
    for which in ("default", "1", "pygeodesic"):
        run = subprocess.run([sys.executable, __file__, "--memory-child", which, str(path), str(subdivide)],
                             capture_output=True, text=True)
        out[which] = float(run.stdout.split()[-1]) if run.returncode == 0 and run.stdout.split() else float("nan")
    return (f"peak memory MiB: ours {out['default']:.1f} (1 thread {out['1']:.1f}), pygeodesic {out['pygeodesic']:.1f}, "
            f"ratio {out['default'] / out['pygeodesic']:.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("meshes", nargs="*")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--smoke", action="store_true")
    parser.add_argument("--no-memory", action="store_true", help="skip the peak-memory processes")
    parser.add_argument("--no-libigl", action="store_true", help="skip libigl (minutes on large meshes)")
    parser.add_argument("--subdivide", type=int, default=0,
                        help="split every face into 4 this many times first (same surface: a larger mesh)")
    parser.add_argument("--memory-child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.memory_child:
        memory_child(*args.memory_child)
        return
    print(machine())
    if args.smoke:
        bench("icosphere(4)", gd.examples.icosphere(4), 1)
        return
    for path in mesh_paths(args.meshes):
        mesh = load_quietly(path).subdivided(args.subdivide)
        name = path.name + (f" (subdivided {args.subdivide}x)" if args.subdivide else "")
        bench(name, mesh, args.repeat, with_libigl=not args.no_libigl)
        if not args.no_memory and mesh.is_edge_manifold and mesh.is_consistently_oriented:
            print(f"{'':20s} {peak_memory(path, args.subdivide)}")


if __name__ == "__main__":
    main()
