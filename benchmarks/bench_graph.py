"""Graph (Dijkstra) distances: geodesia vs scipy.sparse.csgraph.dijkstra on the same meshes, same run.

Times mesh/graph construction and one-source-to-all queries separately (medians of alternating
runs), prints the ratios ours / theirs and the largest difference between the two answers. Our
construction is a full validated TriangleMesh (connectivity, manifoldness, components, boundary);
and its weighted edge graph; scipy's is the bare weighted edge graph built with numpy.

    python benchmarks/bench_graph.py                    # every mesh in ../shared/meshes
    python benchmarks/bench_graph.py macaque_147k.ply   # one mesh
    python benchmarks/bench_graph.py --smoke            # a tiny built-in mesh (CI)
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

import geodesia as gd
from _common import machine, mesh_paths, timed_pair


def scipy_graph(vertices: np.ndarray, faces: np.ndarray) -> sp.csr_matrix:
    """The usual numpy/scipy construction of the weighted edge graph."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    w = np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1)
    n = len(vertices)
    g = sp.coo_matrix((w, (e[:, 0], e[:, 1])), shape=(n, n))
    return (g + g.T).tocsr()


def build_ours(vertices: np.ndarray, faces: np.ndarray) -> gd.TriangleMesh:
    """A validated mesh plus its weighted C++ edge graph: all a graph query needs."""
    mesh = gd.TriangleMesh(vertices, faces)
    mesh.edge_graph
    return mesh


def bench(name: str, vertices: np.ndarray, faces: np.ndarray, repeat: int) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        t_build_ours, t_build_theirs, mesh, graph = timed_pair(
            lambda: build_ours(vertices, faces), lambda: scipy_graph(vertices, faces), repeat)
    solver = gd.GraphSolver(mesh)  # warm caches: edge lengths and the C++ graph
    src = int(np.flatnonzero(mesh.vertex_components >= 0)[0])
    t_ours, t_theirs, d_ours, d_theirs = timed_pair(
        lambda: solver.distance(src), lambda: dijkstra(graph, indices=src), 3 * repeat)
    finite = np.isfinite(d_theirs)
    same_inf = np.array_equal(np.isinf(d_ours), ~finite)
    diff = float(np.max(np.abs(d_ours[finite] - d_theirs[finite]) / np.maximum(d_theirs[finite], 1e-300)))
    return dict(mesh=name, faces=len(faces), build=t_build_ours / t_build_theirs, query=t_ours / t_theirs,
                t_query_theirs=t_theirs, t_query_ours=t_ours, rel_diff=diff if same_inf else np.inf)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("meshes", nargs="*")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--smoke", action="store_true", help="one small built-in mesh, 3 repeats")
    args = parser.parse_args()
    print(machine())
    if args.smoke:
        m = gd.examples.icosphere(4)
        cases = [("icosphere(4)", m.vertices, m.faces)]
        args.repeat = 3
    else:
        cases = [(p.name, *gd.io.read_arrays(p)) for p in mesh_paths(args.meshes)]
    print(f"{'mesh':20s} {'faces':>8s} {'build ours/scipy':>17s} {'query ours/scipy':>17s} "
          f"{'scipy query s':>14s} {'max rel diff':>13s}")
    for name, v, f in cases:
        r = bench(name, v, f, args.repeat)
        print(f"{r['mesh']:20s} {r['faces']:8d} {r['build']:17.2f} {r['query']:17.2f} "
              f"{r['t_query_theirs']:14.4f} {r['rel_diff']:13.1e}")
        if r["rel_diff"] > 1e-12:
            raise SystemExit(f"{name}: geodesia and scipy disagree ({r['rel_diff']:.2e})")


if __name__ == "__main__":
    main()
