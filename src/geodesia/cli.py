"""The ``geodesia`` command: ``info``, ``distance`` and ``demo``.

Errors are one line on stderr and exit status 2; never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path as FilePath
from typing import Any, Sequence

import numpy as np

from . import examples
from ._progress import progress_bar
from .distance import SOLVERS, distance
from .errors import GeodesiaError, GeodesiaWarning
from .io import load, save, save_field
from .mesh import TriangleMesh
from .paths import PATH_METHODS
from .points import SurfacePoint

_FIELD_FORMATS = (".npy", ".txt", ".csv")


def mesh_report(mesh: TriangleMesh) -> dict[str, Any]:
    """The facts ``geodesia info`` prints, as a dict."""
    return {
        "vertices": mesh.n_vertices,
        "faces": mesh.n_faces,
        "edges": mesh.n_edges,
        "components": mesh.n_components,
        "boundary_loops": len(mesh.boundary_loops),
        "boundary_edges": int(len(mesh.boundary_edges)),
        "closed": mesh.is_closed,
        "manifold": mesh.is_manifold,
        "nonmanifold_edges": int(len(mesh.nonmanifold_edges)),
        "nonmanifold_vertices": int(len(mesh.nonmanifold_vertices)),
        "inconsistently_oriented_edges": int(len(mesh.inconsistent_edges)),
        "unreferenced_vertices": int(len(mesh.unreferenced_vertices)),
        "degenerate_faces": int(len(mesh.degenerate_faces)),
        "euler_characteristic": mesh.euler_characteristic,
        "genus": mesh.genus,
        "mean_edge_length": mesh.mean_edge_length,
        "bounding_box": mesh.bounding_box.tolist(),
    }


def _print_report(report: dict[str, Any], name: str) -> None:
    print(f"{name}")
    for key, value in report.items():
        if isinstance(value, float):
            value = f"{value:.6g}"
        print(f"  {key.replace('_', ' '):30s} {value}")


def _load_quietly(path: str) -> TriangleMesh:
    with warnings.catch_warnings():  # info reports degenerate faces itself
        warnings.simplefilter("ignore", GeodesiaWarning)
        return load(path)


def _cmd_info(args: argparse.Namespace) -> int:
    mesh = _load_quietly(args.mesh)
    report = mesh_report(mesh)
    if args.json:
        print(json.dumps(report))
    else:
        _print_report(report, args.mesh)
    return 0


def _source(token: str) -> Any:
    """``V`` (a vertex) or ``F:b0,b1,b2`` (a face point)."""
    token = token.strip()
    if ":" in token:
        face, bary = token.split(":", 1)
        values = [float(x) for x in bary.split(",")]
        if len(values) != 3:
            raise GeodesiaError(f"source {token!r}: a face point is FACE:B0,B1,B2")
        return SurfacePoint(int(face), values)
    try:
        return int(token)
    except ValueError:
        raise GeodesiaError(f"source {token!r} is neither a vertex index nor FACE:B0,B1,B2") from None


def _parse_sources(args: argparse.Namespace) -> list[Any]:
    """--source V | F:b0,b1,b2 | @file (one source per line), repeatable; --source-point F b0 b1 b2."""
    sources: list[Any] = []
    for item in args.source or []:
        if item.startswith("@"):
            lines = FilePath(item[1:]).read_text().split()
            sources.extend(_source(x) for x in lines if x.strip())
        else:
            sources.append(_source(item))
    for face, *bary in args.source_point or []:
        sources.append(SurfacePoint(int(face), [float(b) for b in bary]))
    if not sources:
        raise GeodesiaError("give at least one --source VERTEX (or FACE:B0,B1,B2, or @file)")
    return sources


def _vertex_sources(sources: list[Any]) -> list[int]:
    return [s for s in sources if isinstance(s, int)]


def _write_output(out: str, mesh: TriangleMesh, d: np.ndarray) -> None:
    if FilePath(out).suffix.lower() in _FIELD_FORMATS:
        save_field(out, d)
    else:
        save(out, mesh, vertex_data={"distance": d})


def _summary(d: np.ndarray, seconds: float) -> str:
    finite = d[np.isfinite(d)]
    unreachable = len(d) - len(finite)
    return (f"distance: {len(finite)} vertices reached, {unreachable} unreachable; "
            f"max {finite.max():.6g}, mean {finite.mean():.6g}; {seconds * 1e3:.1f} ms")


def _report(args: argparse.Namespace, text: str, facts: dict) -> None:
    """One summary: a line of text, or with --json a JSON object."""
    print(json.dumps(facts) if getattr(args, "json", False) else text)


# Solver options that belong to one method: (argparse attribute, the method it belongs to).
_METHOD_OPTIONS = {"epsilon": "exact", "update": "fast_marching"}


def _method_options(args: argparse.Namespace) -> dict:
    """The method-specific flags given (``--epsilon`` for exact, ``--update`` for fast_marching)
    as solver options; a flag given with another method is a user error."""
    options = {}
    for name, method in _METHOD_OPTIONS.items():
        value = getattr(args, name, None)
        if value is None:
            continue
        if args.method != method:
            raise GeodesiaError(f"--{name} is an option of --method {method}, not {args.method}")
        options[name] = value
    return options


def _show_progress(args: argparse.Namespace) -> bool:
    """--progress / --no-progress; by default on when stderr is a terminal."""
    return sys.stderr.isatty() if args.progress is None else bool(args.progress)


def _cmd_distance(args: argparse.Namespace) -> int:
    mesh = _load_quietly(args.mesh)
    sources = _parse_sources(args)
    t0 = time.perf_counter()
    options = {} if args.max_distance is None else {"max_distance": args.max_distance}
    options.update(_method_options(args))
    d = distance(mesh, sources, method=args.method, **options)
    seconds = time.perf_counter() - t0
    if args.output:
        _write_output(args.output, mesh, d)
    finite = d[np.isfinite(d)]
    _report(args, f"{args.mesh}: {mesh.n_vertices} vertices, {mesh.n_faces} faces; method {args.method}\n"
                  + _summary(d, seconds) + (f"\nwrote {args.output}" if args.output else ""),
            {"mesh": args.mesh, "method": args.method, "n_vertices": mesh.n_vertices, "reached": int(len(finite)),
             "unreachable": int(len(d) - len(finite)), "max": float(finite.max()), "mean": float(finite.mean()),
             "seconds": seconds, "output": args.output})
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    from .paths import geodesic_path
    from .viz import show

    mesh = _load_quietly(args.mesh)
    field, paths, sources = None, [], []
    if args.source or args.source_point:
        sources_arg = _parse_sources(args)
        field = distance(mesh, sources_arg, method=args.method)
        sources = _vertex_sources(sources_arg)
    if args.path:
        a, b = args.path
        paths.append(geodesic_path(mesh, a, b, method=args.path_method))
    out = show(mesh, field, args.output, paths=paths, sources=sources, title=FilePath(args.mesh).name,
               max_faces=args.max_faces)
    print(f"wrote {out} (open it in a browser; it works offline)")
    return 0


def _cmd_path(args: argparse.Namespace) -> int:
    from .paths import geodesic_path

    mesh = _load_quietly(args.mesh)
    t0 = time.perf_counter()
    path = geodesic_path(mesh, args.source, args.target, method=args.method)
    seconds = time.perf_counter() - t0
    if args.output:
        np.save(args.output, path.points) if args.output.endswith(".npy") else np.savetxt(args.output, path.points)
    _report(args, f"path {args.source} -> {args.target} ({args.method}): length {path.length:.6g}, {len(path)} points; "
                  f"{seconds * 1e3:.1f} ms" + (f"\nwrote {args.output}" if args.output else ""),
            {"source": args.source, "target": args.target, "method": args.method, "length": path.length,
             "points": len(path), "seconds": seconds, "output": args.output})
    return 0


def _cmd_remesh(args: argparse.Namespace) -> int:
    from .apps import geodesic_remesh

    mesh = _load_quietly(args.mesh)
    t0 = time.perf_counter()
    result = geodesic_remesh(mesh, args.n, method=args.method, density="curvature" if args.adaptive else None,
                             progress=_show_progress(args))
    seconds = time.perf_counter() - t0
    out = result.mesh
    save(args.output, out)
    _report(args, f"remeshed to {out.n_vertices} vertices, {out.n_faces} faces ({result.added} added by topology "
                  f"fixes; Euler characteristic {out.euler_characteristic}) in {seconds:.2f} s\nwrote {args.output}",
            {"vertices": out.n_vertices, "faces": out.n_faces, "added": result.added,
             "euler_characteristic": out.euler_characteristic, "seconds": seconds, "output": args.output})
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    """Every distance method on a built-in mesh with a known answer: time and mean error."""
    from .distance import SOLVERS

    mesh = _DEMO_MESHES[args.mesh]()
    exact = mesh.analytic_distance(0)
    rows = []
    methods = sorted(SOLVERS) if args.methods is None else args.methods.split(",")
    unknown = sorted(set(methods) - set(SOLVERS))
    if unknown:
        raise GeodesiaError(f"unknown method(s) {', '.join(unknown)}; available: {', '.join(sorted(SOLVERS))}")
    with progress_bar(len(methods), "methods", _show_progress(args)) as bar:
        for method in methods:
            t0 = time.perf_counter()
            d = distance(mesh, 0, method=method)
            seconds = time.perf_counter() - t0
            ok = np.isfinite(exact) & np.isfinite(d)
            rows.append({"method": method, "seconds": seconds,
                         "mean_error": float(np.mean(np.abs(d[ok] - exact[ok])) / max(float(np.max(exact[ok])), 1e-300))})
            bar.update(1)
    if args.json:
        print(json.dumps({"mesh": args.mesh, "n_vertices": mesh.n_vertices, "results": rows}))
    else:
        print(f"{args.mesh}: {mesh.n_vertices} vertices, source 0, error relative to the largest distance")
        for r in rows:
            print(f"  {r['method']:15s} {r['seconds'] * 1e3:9.1f} ms   mean error {r['mean_error']:.2e}")
    return 0


def _cmd_pairwise(args: argparse.Namespace) -> int:
    from .scale import pairwise_distances

    mesh = _load_quietly(args.mesh)
    sources = None if args.sources is None else np.array([int(x) for x in args.sources.split(",")])
    out = args.output if args.output and args.output.endswith(".zarr") else None
    t0 = time.perf_counter()
    D = pairwise_distances(mesh, sources, method=args.method, out=out, chunk=args.chunk, workers=args.workers,
                           max_distance=args.max_distance, client="local" if args.dask else None,
                           progress=_show_progress(args), **_method_options(args))
    seconds = time.perf_counter() - t0
    shape = D.shape
    print(f"{args.mesh}: {shape[0]} x {shape[1]} distances ({args.method}) in {seconds:.2f} s")
    if args.output and out is None:
        if hasattr(D, "toarray"):  # sparse: store as .npz
            import scipy.sparse as sparse

            sparse.save_npz(args.output, D)
        else:
            np.save(args.output, D)
    if args.output:
        print(f"wrote {args.output}")
    return 0


def _cmd_batch(args: argparse.Namespace) -> int:
    from .scale_dask import batch_distances

    folder = FilePath(args.folder)
    paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".obj", ".off", ".ply", ".stl", ".vtk"))
    if not paths:
        raise GeodesiaError(f"no mesh files (.obj .off .ply .stl .vtk) in {folder}")
    sources = [int(x) for x in args.sources.split(",")]
    t0 = time.perf_counter()
    result = batch_distances(paths, sources=sources, method=args.method, out=args.output, client="local",
                             workers=args.workers, progress=_show_progress(args))
    seconds = time.perf_counter() - t0
    print(f"{len(result['results'])} of {len(paths)} meshes done ({args.method}, {len(sources)} sources) "
          f"in {seconds:.1f} s")
    for path, message in sorted(result["errors"].items()):
        print(f"skipped {path}: {message}")
    if args.output:
        print(f"wrote {args.output}")
    return 0


_DEMO_MESHES = {
    "icosphere": lambda: examples.icosphere(4),
    "cylinder": lambda: examples.cylinder(64, 33),
    "cone": lambda: examples.cone(64, 24),
    "plane_with_hole": lambda: examples.plane_with_hole(51),
    "torus": lambda: examples.torus(96, 48),
}


def _cmd_demo(args: argparse.Namespace) -> int:
    mesh = _DEMO_MESHES[args.mesh]()
    out_dir = FilePath(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    source = 0
    t0 = time.perf_counter()
    d = distance(mesh, source, method=args.method)
    seconds = time.perf_counter() - t0
    print(f"demo: {args.mesh} with {mesh.n_vertices} vertices and {mesh.n_faces} faces, "
          f"source vertex {source}, method {args.method}")
    print(_summary(d, seconds))
    if mesh.has_analytic_distance:
        truth = mesh.analytic_distance(source)
        err = np.abs(d - truth)
        kind = "exact" if mesh.analytic_is_exact else "smooth-limit"
        print(f"error against the {kind} geodesic distance: mean {err.mean() / truth.max():.2%}, "
              f"max {err.max() / truth.max():.2%} of the largest distance")
    field_path = out_dir / "demo_distance.npy"
    save_field(field_path, d)
    save(out_dir / "demo_distance.ply", mesh, vertex_data={"distance": d})
    print(f"wrote {field_path} and {out_dir / 'demo_distance.ply'}")
    from . import viz

    # Look at the source from 50 degrees off, so near and far distances both show.
    p = mesh.vertices[source]
    azim = float(np.degrees(np.arctan2(p[1], p[0]))) + 50
    elev = float(np.degrees(np.arcsin(np.clip(p[2] / (np.linalg.norm(p) + 1e-300), -1, 1))))
    try:
        print(f"wrote {viz.render_png(mesh, d, out_dir / 'demo.png', elev=elev, azim=azim)}")
    except GeodesiaError as exc:
        print(f"no PNG: {exc}")
    try:
        print(f"wrote {viz.show(mesh, d, out_dir / 'demo.html')}")
    except GeodesiaError as exc:
        print(f"no HTML view: {exc}")
    return 0


def _add_progress_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="a progress bar on stderr (default: when stderr is a terminal)")


def _add_source_options(p: argparse.ArgumentParser) -> None:
    """--source / --source-point, read by `_parse_sources`."""
    p.add_argument("--source", "-s", action="append", metavar="SOURCE",
                   help="a vertex V, a face point F:B0,B1,B2 or @file with one per line (repeatable)")
    p.add_argument("--source-point", action="append", nargs=4, metavar=("FACE", "B0", "B1", "B2"),
                   help="source inside a face, by barycentric coordinates (repeatable)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="geodesia", description="Geodesic distances, paths and their applications on triangle meshes.",
        formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  geodesia demo                                        # a built-in mesh: field, pictures, page
  geodesia info bunny.obj --json
  geodesia distance bunny.obj -s 0 -s 5:0.2,0.3,0.5 -m exact -o d.ply
  geodesia path bunny.obj -s 0 -t 1234 -m flip -o path.npy
  geodesia view bunny.obj -s 0 --path 0 1234 -o view.html
  geodesia remesh bunny.obj -n 5000 --adaptive -o bunny_5k.ply
  geodesia pairwise bunny.obj --sources 0,5,9 -m heat -o D.npy
  geodesia batch meshes/ --sources 0 -m heat -o all.zarr
  geodesia bench --mesh cone --json
run "geodesia COMMAND --help" for each command's options.""")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("info", help="counts, boundary, manifoldness, genus and bad elements of a mesh")
    p.add_argument("mesh")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_info)

    p = sub.add_parser("distance", help="distance field from sources")
    p.add_argument("mesh")
    _add_source_options(p)
    p.add_argument("--method", "-m", default="graph", choices=sorted(SOLVERS))
    p.add_argument("--max-distance", type=float, default=None)
    p.add_argument("--epsilon", type=float, default=None, help="with -m exact: the approximate mode, within this relative error")
    p.add_argument("--update", choices=("planar", "circular"), default=None,
                   help="with -m fast_marching: the triangle update (circular: Novotni & Klein's wavefront)")
    p.add_argument("--output", "-o", help=".npy/.txt/.csv field, or .ply/.vtk mesh with the field")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(run=_cmd_distance)

    p = sub.add_parser("view", help="an interactive offline HTML view: field, isolines, sources, paths")
    p.add_argument("mesh")
    _add_source_options(p)
    p.add_argument("--method", "-m", default="heat", choices=sorted(SOLVERS), help="distance method for the field")
    p.add_argument("--path", nargs=2, type=int, metavar=("FROM", "TO"), help="draw a geodesic path too")
    p.add_argument("--path-method", default="exact", choices=sorted(PATH_METHODS))
    p.add_argument("--max-faces", type=int, default=200_000, help="decimate the display (never the data) above this")
    p.add_argument("--output", "-o", default="geodesia.html")
    p.set_defaults(run=_cmd_view)

    p = sub.add_parser("path", help="a geodesic path between two vertices")
    p.add_argument("mesh")
    p.add_argument("--source", "-s", type=int, required=True)
    p.add_argument("--target", "-t", type=int, required=True)
    p.add_argument("--method", "-m", default="fast_marching", choices=sorted(PATH_METHODS))
    p.add_argument("--output", "-o", help=".npy or text file of the path's (k, 3) points")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(run=_cmd_path)

    p = sub.add_parser("remesh", help="geodesic Delaunay remeshing with n well-spread vertices")
    p.add_argument("mesh")
    p.add_argument("-n", type=int, required=True, help="number of vertices (a few more may be added)")
    p.add_argument("--method", "-m", default="fast_marching", choices=sorted(SOLVERS))
    p.add_argument("--adaptive", action="store_true", help="denser where the mean curvature is high")
    p.add_argument("--output", "-o", required=True, help="output mesh (.obj, .off, .ply, .stl, ...)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    _add_progress_option(p)
    p.set_defaults(run=_cmd_remesh)

    p = sub.add_parser("bench", help="time every distance method on a built-in mesh with a known answer")
    p.add_argument("--mesh", default="cylinder", choices=sorted(set(_DEMO_MESHES) - {"torus"}),
                   help="a built-in mesh with an analytic distance")
    p.add_argument("--methods", default=None, help="comma-separated (default: all)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    _add_progress_option(p)
    p.set_defaults(run=_cmd_bench)

    p = sub.add_parser("pairwise", help="a distance matrix (sources x all vertices)")
    p.add_argument("mesh")
    p.add_argument("--sources", help="comma-separated vertex indices (default: all vertices)")
    p.add_argument("--method", "-m", default="exact", choices=sorted(SOLVERS))
    p.add_argument("--max-distance", type=float, default=None, help="sparse result (.npz) beyond which nothing is stored")
    p.add_argument("--chunk", type=int, default=None, help="sources per task (default: 64 for heat, else up to 64 with 4 tasks per worker)")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--output", "-o", help=".zarr (resumable), .npy, or .npz with --max-distance")
    p.add_argument("--dask", action="store_true", help="run on a dask LocalCluster of --workers processes")
    p.add_argument("--epsilon", type=float, default=None, help="with -m exact: the approximate mode")
    _add_progress_option(p)
    p.set_defaults(run=_cmd_pairwise)

    p = sub.add_parser("batch", help="distances on every mesh of a folder (dask; bad meshes are skipped)")
    p.add_argument("folder")
    p.add_argument("--sources", default="0", help="comma-separated vertex indices")
    p.add_argument("--method", "-m", default="fast_marching", choices=sorted(SOLVERS))
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--output", "-o", help="a .zarr store: one group per mesh with its metadata")
    _add_progress_option(p)
    p.set_defaults(run=_cmd_batch)

    p = sub.add_parser("demo", help="run on a built-in example mesh and write a field and pictures")
    p.add_argument("--mesh", default="icosphere", choices=sorted(_DEMO_MESHES))
    p.add_argument("--method", "-m", default="heat", choices=sorted(SOLVERS))
    p.add_argument("--out-dir", default="geodesia-demo")
    p.set_defaults(run=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Exit status 0 ok, 1 user error (bad arguments, files or input, named in one line), 2 internal
    error (a bug or a third-party failure, also one line)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (its own message, then 1)
        return 0 if exc.code in (0, None) else 1
    try:
        return int(args.run(args))
    except (GeodesiaError, ValueError, OSError) as exc:
        print(f"geodesia: error: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # a bug or a third-party failure: still one line, named
        print(f"geodesia: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
