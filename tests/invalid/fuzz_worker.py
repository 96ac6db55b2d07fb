"""Fuzz every public entry point in this process: hypothesis draws a mesh (valid, adversarial or
broken) and a call with good or malformed arguments. Only ValueError, TypeError and documented
GeodesiaErrors (with warnings allowed) may come out; anything else exits 3. Each example is
printed before it runs, so a crash (which kills this process) names its input to the parent.

    python tests/invalid/fuzz_worker.py --examples 200 --seed 0
"""

from __future__ import annotations

import argparse
import sys
import warnings

import numpy as np
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

import geodesia as gd
from geodesia.distance import SOLVERS


def _mesh(kind: str, scale: float, rng: np.random.Generator) -> gd.TriangleMesh:
    ex = gd.examples
    base = {"sphere": lambda: ex.icosphere(1), "plane": lambda: ex.plane_grid(5, 4), "torus": lambda: ex.torus(8, 5),
            "hole": lambda: ex.plane_with_hole(6, hole=(0.4, 0.6)), "tetra": ex.tetrahedron}
    v, f = None, None
    if kind in base:
        m = base[kind]()
        v, f = m.vertices.copy(), m.faces.copy()
    elif kind == "folded":  # a plane folded onto itself, zero-area slivers
        m = ex.plane_grid(5, 5)
        v, f = m.vertices.copy(), m.faces.copy()
        v[::3, 2] = 0
        v[5:10, :2] = v[5]
    elif kind == "sliver":
        v = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1e-9, 0], [0.5, -1, 0]], float)
        f = np.array([[0, 1, 2], [1, 0, 3]])
    elif kind == "duplicated":  # two vertices at one position
        m = ex.icosphere(1)
        v, f = np.vstack([m.vertices, m.vertices[:1]]), m.faces.copy()
        f[f == 1] = m.n_vertices
    elif kind == "isolated":
        m = ex.plane_grid(4, 4)
        v, f = np.vstack([m.vertices, [[5, 5, 5]]]), m.faces
    elif kind == "fin":  # three faces on one edge
        v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
        f = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    elif kind == "bowtie":
        v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], float)
        f = np.array([[0, 1, 2], [0, 3, 4]])
    elif kind == "components":
        m = ex.tetrahedron()
        v = np.vstack([m.vertices + [3 * i, 0, 0] for i in range(6)])
        f = np.vstack([m.faces + 4 * i for i in range(6)])
    elif kind == "soup":
        v = rng.normal(size=(8, 3))
        f = rng.integers(0, 8, size=(10, 3))
    return gd.TriangleMesh(v * scale, f)


MESH_KINDS = ["sphere", "plane", "torus", "hole", "tetra", "folded", "sliver", "duplicated", "isolated", "fin",
              "bowtie", "components", "soup"]
BAD_INDICES = [0, 1, -1, 10**9, 2**40, np.int64(3), 3.5, np.nan, "a", None, [0, 2], [], np.array([[0]]), True]


def _point(draw, n_faces):
    choice = draw(st.sampled_from(["vertex", "face", "bad"]))
    if choice == "vertex":
        return draw(st.integers(-2, 40))
    if choice == "face":
        b = draw(st.lists(st.floats(-0.5, 1.5) | st.sampled_from([np.nan, np.inf, 1 / 3]), min_size=3, max_size=3))
        return gd.SurfacePoint(draw(st.integers(-1, n_faces + 1)), b)
    return draw(st.sampled_from(BAD_INDICES))


def _calls(mesh, draw):
    """One call on ``mesh``: (label, function)."""
    p, q = _point(draw, mesh.n_faces), _point(draw, mesh.n_faces)
    method = draw(st.sampled_from(sorted(SOLVERS) + ["nope"]))
    path_method = draw(st.sampled_from(sorted(gd.paths.PATH_METHODS)))
    vec = draw(st.sampled_from([[1.0, 0.2, 0.1], [0, 0, 0], [np.nan, 1, 0], [1, 2], "x"]))
    length = draw(st.sampled_from([0.5, 0.0, -1.0, np.inf, np.nan, 1e300]))
    md = draw(st.sampled_from([None, 0.5, -1.0, np.nan, np.inf]))
    vs = draw(st.lists(st.integers(-1, 30), min_size=0, max_size=5))
    n = draw(st.sampled_from([4, 5, 0, -3, 10**6]))
    options = {"max_distance": md} if md is not None else {}
    return draw(st.sampled_from([
        (f"distance({p!r}, {method}, {options})", lambda: gd.distance(mesh, p, method=method, **options)),
        (f"geodesic_path({p!r}, {q!r}, {path_method})", lambda: gd.geodesic_path(mesh, p, q, method=path_method)),
        (f"trace_geodesic({p!r}, {vec!r}, {length!r})", lambda: gd.trace_geodesic(mesh, p, vec, length)),
        (f"exp_map({p!r}, {vec!r})", lambda: gd.exp_map(mesh, p, [vec])),
        (f"flip.path_through({vs})", lambda: gd.FlipGeodesicSolver(mesh).path_through(vs)),
        (f"flip.loop({vs})", lambda: gd.FlipGeodesicSolver(mesh).loop(vs)),
        (f"flip.bezier({vs})", lambda: gd.FlipGeodesicSolver(mesh).bezier(vs, 2)),
        (f"correct_path(graph {p!r} {q!r})", lambda: gd.correct_path(mesh, gd.geodesic_path(mesh, p, q))),
        (f"voronoi({vs})", lambda: gd.voronoi(mesh, vs)),
        (f"farthest_point_sampling({n})", lambda: gd.farthest_point_sampling(mesh, n)),
        (f"geodesic_remesh({n})", lambda: gd.geodesic_remesh(mesh, n, max_added=10)),
        (f"pairwise_distances({vs}, {method})", lambda: gd.pairwise_distances(mesh, vs or None, method=method)),
    ]))


ALLOWED = (ValueError, TypeError, gd.GeodesiaError)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--examples", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--verbose", action="store_true", help="print plain ValueErrors (not geodesia's)")
    args = parser.parse_args()
    failures = []
    outcomes: dict = {}

    @seed(args.seed)
    @settings(max_examples=args.examples, deadline=None, database=None, derandomize=False,
              suppress_health_check=list(HealthCheck))
    @given(st.data())
    def run(data):
        kind = data.draw(st.sampled_from(MESH_KINDS))
        scale = data.draw(st.sampled_from([1.0, 1e-300, 1e300, 1e-8, 1e8]))
        rng = np.random.default_rng(data.draw(st.integers(0, 10)))
        label = f"mesh {kind} x{scale:g}"
        print("EXAMPLE", label, flush=True)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                mesh = _mesh(kind, scale, rng)
        except ALLOWED:
            return
        name, call = _calls(mesh, data.draw)
        print("EXAMPLE", label, name, flush=True)
        entry = name.split("(")[0]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                call()
            outcomes[entry, "ok"] = outcomes.get((entry, "ok"), 0) + 1
        except ALLOWED as exc:
            outcomes[entry, type(exc).__name__] = outcomes.get((entry, type(exc).__name__), 0) + 1
            if type(exc) is ValueError and "--verbose" in sys.argv:
                print("PLAIN", name, exc, flush=True)
        except Exception as exc:  # noqa: BLE001 - the point is to catch what must not escape
            failures.append(f"{label} {name}: {type(exc).__name__}: {exc}")

    run()
    print("OUTCOMES", sorted(outcomes.items()), flush=True)
    for f in failures:
        print("FAILURE", f, flush=True)
    return 3 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
