"""Straightest geodesics: geodesia vs potpourri3d's GeodesicTracer, same traces, same run.

200 traces from random face points, random tangent directions, length 0.5 × bounding-box diagonal
(as in PEERS.md); the time per trace (ratio ours / potpourri3d, medians of 5 alternating runs) and
how far the end points differ; the same for vertex starts (times only).

    python benchmarks/bench_trace.py [meshes...]
    python benchmarks/bench_trace.py --smoke
"""

from __future__ import annotations

import argparse

import numpy as np

import geodesia as gd
from _common import load_quietly, machine, mesh_paths, peers_accept, timed, timed_pair


def bench(name, mesh, n):
    import potpourri3d as pp3d

    rng = np.random.default_rng(0)
    faces = rng.integers(0, mesh.n_faces, n)
    bary = rng.dirichlet([1, 1, 1], n)
    normals = mesh.face_normals[faces]
    dirs = rng.normal(size=(n, 3))
    dirs -= np.einsum("ij,ij->i", dirs, normals)[:, None] * normals
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    L = 0.5 * mesh.diagonal
    tracer = pp3d.GeodesicTracer(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    # Medians of alternating runs (the machine is noisy).
    t_ours, t_pp, ends_ours, ends_pp = timed_pair(
        lambda: [gd.trace_geodesic(mesh, gd.SurfacePoint(int(f), b), d, L).path.points[-1]
                 for f, b, d in zip(faces, bary, dirs)],
        lambda: [np.asarray(tracer.trace_geodesic_from_face(int(f), b, d * L))[-1] for f, b, d in zip(faces, bary, dirs)],
        5)
    t_batch, _, batch = timed(lambda: gd.trace_geodesics(mesh, gd.SurfacePoints(faces, bary), dirs, L), 5)
    ends_batch = np.einsum("kc,kcd->kd", batch.end_point.barycentric, mesh.vertices[mesh.faces[batch.end_point.faces]])
    assert np.allclose(ends_batch, np.array(ends_ours), atol=1e-12)
    # Vertex starts: potpourri3d projects the 3D direction onto its own vertex tangent plane, we onto
    # the face whose corner holds it, so only the times compare.
    verts = rng.integers(0, mesh.n_vertices, n)
    vdirs = rng.normal(size=(n, 3))
    t_vert, t_vert_pp, _, _ = timed_pair(
        lambda: [gd.trace_geodesic(mesh, int(v), d, L) for v, d in zip(verts, vdirs)],
        lambda: [tracer.trace_geodesic_from_vertex(int(v), d / np.linalg.norm(d) * L) for v, d in zip(verts, vdirs)],
        5)
    diff = np.linalg.norm(np.array(ends_ours) - np.array(ends_pp), axis=1) / mesh.diagonal
    print(f"{name:20s} {mesh.n_faces:7d} F  per trace ours {t_ours / n * 1e6:.0f} µs, potpourri3d {t_pp / n * 1e6:.0f} µs "
          f"(ratio {t_ours / t_pp:.2f}); batched {t_batch / n * 1e6:.0f} µs (ratio {t_batch / t_pp:.2f}); end points agree within 1e-6·diag on {np.mean(diff < 1e-6):.0%}, "
          f"median gap {np.median(diff):.1e}·diag; from vertices ours/potpourri3d {t_vert / t_vert_pp:.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("meshes", nargs="*")
    parser.add_argument("-n", type=int, default=200)
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args()
    print(machine())
    if args.smoke:
        bench("icosphere(4)", gd.examples.icosphere(4), 20)
        return
    for path in mesh_paths(args.meshes):
        mesh = load_quietly(path)
        if not peers_accept(mesh):
            continue
        bench(path.name, mesh, args.n)


if __name__ == "__main__":
    main()
