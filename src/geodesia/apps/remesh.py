"""Geodesic Delaunay remeshing (Peyré & Cohen §4.2–4.3): farthest point samples, their geodesic
Voronoi cells, and the dual triangles at the points where three cells meet."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .._progress import progress_bar
from ..errors import GeodesiaWarning, InputError, MeshError, SolverError
from ..mesh import TriangleMesh
from ._solvers import make_solver
from .sampling import FarthestSampler, weighted_edge_lengths

__all__ = ["RemeshResult", "geodesic_remesh", "remesh_from_sampler"]


@dataclass(frozen=True, eq=False)
class RemeshResult:
    """A geodesic Delaunay remesh.

    Attributes
    ----------
    mesh : the new `TriangleMesh`; its vertices are input vertices (so they lie on the surface).
    samples : (k,) the input vertex of each new vertex.
    labels : (n,) for each input vertex, the new vertex whose Voronoi cell holds it.
    added : samples the topology fixes added beyond the ``n`` asked for.
    """

    mesh: TriangleMesh
    samples: np.ndarray
    labels: np.ndarray
    added: int


def geodesic_remesh(mesh: TriangleMesh, n: int, *, method: str = "fast_marching", density: Any = None,
                    seed: int = 0, max_added: int | None = None, delaunay_flips: bool = True,
                    progress: bool = False) -> RemeshResult:
    """Remesh with ``n`` (or a few more) geodesically well-spread vertices.

    ``n`` farthest point samples (under the metric ``density`` W(x): None for uniform, a per-vertex
    array, or ``"curvature"`` for W = 1 + |H| / median |H| clipped to 10, H the mean curvature)
    define geodesic Voronoi cells (each input vertex labelled by its nearest sample); each input
    face whose corners lie in three cells holds a Voronoi vertex and gives the Delaunay triangle of
    those three samples, oriented like the face. The dual is a valid triangulation only when the
    cells satisfy the closed-ball property, so before building it the cells are checked and a
    sample is added where they fail (then checked again): a cell in several pieces or not a disk,
    two cells meeting along two separate arcs, three cells meeting at two separate points, a cell
    reaching the boundary whose sample is not on it, or one that touches a boundary loop twice
    (this keeps boundary edges by splitting them, §4.3). The output is checked to be a manifold,
    consistently oriented mesh with the input's Euler characteristic, boundary loops and
    components; `SolverError` if ``max_added`` extra samples (default 2n + 100) do not get there.

    Vertex labels place each Voronoi vertex only to within a face, so near-cocircular samples may
    get the other diagonal; ``delaunay_flips`` (default) then flips every edge whose opposite
    angles sum to more than π (the output's intrinsic Delaunay triangulation, kept only when it is
    still a valid mesh of the same vertices): on a plane the result is the Delaunay triangulation
    of the samples. ``progress``: a progress bar on stderr over the samples (and the added ones).
    """
    where = "geodesic_remesh"
    if not isinstance(mesh, TriangleMesh):
        raise InputError(f"{where}: mesh must be a TriangleMesh; got {type(mesh).__name__}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 4:
        raise InputError(f"{where}: n must be an integer >= 4; got {n!r}")
    mesh.require_manifold(where)
    if not mesh.is_consistently_oriented:
        raise MeshError(f"{where}: needs consistently oriented faces (edge {int(mesh.inconsistent_edges[0])} is not)")
    mesh.require_nondegenerate(where)
    referenced = np.asarray(mesh.vertex_components) >= 0
    if n > int(referenced.sum()):
        raise InputError(f"{where}: n={n} exceeds the {int(referenced.sum())} vertices of the mesh")
    options = {}
    if density is not None:
        weights = _curvature_density(mesh) if isinstance(density, str) and density == "curvature" else density
        options["edge_lengths"] = weighted_edge_lengths(mesh, weights, where, "density")
    sampler = FarthestSampler(make_solver(mesh, method, where, **options), mesh)
    return remesh_from_sampler(mesh, sampler, n, seed=seed, max_added=max_added, delaunay_flips=delaunay_flips,
                               where=where, progress=progress)


def remesh_from_sampler(mesh: TriangleMesh, sampler: FarthestSampler, n: int, *, seed: int = 0,
                        max_added: int | None = None, delaunay_flips: bool = True,
                        where: str = "geodesic_remesh", progress: bool = False) -> RemeshResult:
    """The remeshing loop on any distance (the sampler's solver): sample, check, fix, dualise."""
    with progress_bar(n, "samples", progress) as bar:
        return _remesh_loop(mesh, sampler, n, seed, max_added, delaunay_flips, where, bar)


def _remesh_loop(mesh, sampler, n, seed, max_added, delaunay_flips, where, bar) -> RemeshResult:
    referenced = np.asarray(mesh.vertex_components) >= 0
    boundary = np.flatnonzero(np.asarray(mesh.is_boundary_vertex) & referenced)
    if len(boundary):
        start = int(boundary[0])
    else:
        start = int(np.random.default_rng(seed).choice(np.flatnonzero(referenced)))
    sampler.add(start)
    bar.update(1)
    while len(sampler.samples) < n:
        far, radius = sampler.farthest()
        sampler.add(far, radius)
        bar.update(1)
    cap = (2 * n + 100) if max_added is None else int(max_added)
    checks = _CellChecks(mesh)
    for added in range(cap + 1):
        labels = sampler.labels
        fix = checks.first_problem(labels, sampler.distance, np.asarray(sampler.samples))
        if fix is None:
            out = _dual(mesh, labels, np.asarray(sampler.samples))
            if out is not None and delaunay_flips:
                out = _flipped_to_delaunay(out, mesh)
            if out is not None:
                samples = np.asarray(sampler.samples, dtype=np.int64)
                lab = labels.copy()
                for a in (samples, lab):
                    a.flags.writeable = False
                return RemeshResult(out, samples, lab, added)
            fix, _ = sampler.farthest()  # checks passed but the dual is still invalid: refine
        if added == cap:
            break
        sampler.add(int(fix), sampler.farthest()[1])
        bar.total += 1  # a topology fix: one more sample than asked
        bar.update(1)
    raise SolverError(f"{where}: no valid Delaunay triangulation after {cap} extra samples; ask for more samples")


def _curvature_density(mesh: TriangleMesh) -> np.ndarray:
    """W = 1 + |H| / median |H| (clipped to 10), H from the cotan Laplacian of the positions."""
    from .. import operators

    t = operators.mesh_arrays(mesh)
    L = operators.cotan_laplacian(t.faces, t.lengths, t.n_vertices)
    M = operators.mass_matrix(t.faces, t.lengths, t.n_vertices)
    area = np.maximum(np.asarray(M.diagonal()), 1e-300)
    H = np.linalg.norm(L @ mesh.vertices, axis=1) / (2 * area)
    H[~(np.asarray(mesh.vertex_components) >= 0)] = 0
    scale = np.median(H[H > 0]) if np.any(H > 0) else 1.0
    return np.clip(1 + H / scale, 1, 10)


class _CellChecks:
    """The closed-ball property of the Voronoi cells, checked on vertex labels."""

    def __init__(self, mesh: TriangleMesh):
        self.mesh = mesh
        self.faces = np.asarray(mesh.faces)
        self.edges = np.asarray(mesh.edges)
        self.face_edges = np.asarray(mesh.face_edges, dtype=np.int64)
        self.loops = mesh.boundary_loops
        self.on_boundary = np.asarray(mesh.is_boundary_vertex)
        # Face adjacency across interior edges.
        ef = np.asarray(mesh.edge_faces)
        both = (ef >= 0).all(axis=1)
        self.face_pairs = ef[both]

    def first_problem(self, labels: np.ndarray, dist: np.ndarray, samples: np.ndarray) -> int | None:
        """A vertex to add as a sample where the cells fail the property; None when they pass."""
        for check in (self._split_cells, self._boundary_cells, self._cell_disks, self._arcs, self._triple_points):
            v = check(labels, dist, samples)
            if v is not None:
                return v
        return None

    @staticmethod
    def _farthest(vertices: np.ndarray, dist: np.ndarray) -> int:
        return int(vertices[np.argmax(dist[vertices])])

    def _split_cells(self, labels, dist, samples):
        e = self.edges
        same = labels[e[:, 0]] == labels[e[:, 1]]
        n = len(labels)
        g = sp.csr_matrix((np.ones(int(same.sum())), (e[same, 0], e[same, 1])), shape=(n, n))
        _, comp = connected_components(g, directed=False)
        used = labels >= 0
        pairs = np.unique(np.stack([labels[used], comp[used]], 1), axis=0)
        counts = np.bincount(pairs[:, 0], minlength=len(samples))
        bad = np.flatnonzero(counts > 1)
        if not len(bad):
            return None
        a = int(bad[0])
        stray = np.flatnonzero((labels == a) & (comp != comp[samples[a]]))
        return self._farthest(stray, dist)

    def _boundary_cells(self, labels, dist, samples):
        if not len(self.loops):
            return None
        sample_on_boundary = self.on_boundary[samples]
        for loop in self.loops:
            lab = labels[loop]
            # A boundary-touching cell's sample must be on the boundary.
            off = np.flatnonzero(~sample_on_boundary[lab])
            if len(off):
                return self._farthest(loop[lab == lab[off[0]]], dist)
            # Each cell touches the loop along one run.
            starts = np.flatnonzero(lab != np.roll(lab, 1))
            if len(starts) == 0:
                continue
            run_labels = lab[starts]
            values, counts = np.unique(run_labels, return_counts=True)
            if np.any(counts > 1):
                a = values[np.argmax(counts > 1)]
                # The run without the sample gets a sample of its own.
                run_of = np.cumsum(np.isin(np.arange(len(lab)), starts)) - 1
                if starts[0] != 0:
                    run_of = np.where(run_of < 0, len(starts) - 1, run_of)
                runs = np.flatnonzero(run_labels == a)
                with_sample = {int(run_of[i]) for i in np.flatnonzero(loop == samples[a])}
                for r in runs:
                    if int(r) not in with_sample:
                        return self._farthest(loop[run_of == r], dist)
        return None

    def _cell_disks(self, labels, dist, samples):
        k = len(samples)
        lf = labels[self.faces]
        le = labels[self.edges]
        v = np.bincount(labels[labels >= 0], minlength=k)
        e_in = (le[:, 0] == le[:, 1]) & (le[:, 0] >= 0)
        e = np.bincount(le[e_in, 0], minlength=k)
        f_in = (lf[:, 0] == lf[:, 1]) & (lf[:, 1] == lf[:, 2]) & (lf[:, 0] >= 0)
        f = np.bincount(lf[f_in, 0], minlength=k)
        bad = np.flatnonzero(v - e + f != 1)
        if not len(bad):
            return None
        return self._farthest(np.flatnonzero(labels == bad[0]), dist)

    def _arcs(self, labels, dist, samples):
        """Two cells must meet along one connected arc: the edges they split, joined through faces."""
        le = labels[self.edges]
        cut = np.flatnonzero(le[:, 0] != le[:, 1])
        if not len(cut):
            return None
        key = np.sort(le[cut], axis=1)
        # Two cut edges of the same pair are adjacent when they lie on one face.
        fe = self.face_edges
        index = np.full(len(self.edges), -1)
        index[cut] = np.arange(len(cut))
        rows, cols = [], []
        for i in range(3):
            for j in range(i + 1, 3):
                a, b = index[fe[:, i]], index[fe[:, j]]
                ok = (a >= 0) & (b >= 0)
                a, b = a[ok], b[ok]
                same = np.all(key[a] == key[b], axis=1)
                rows.append(a[same])
                cols.append(b[same])
        stray = _stray_cluster(key, np.concatenate(rows), np.concatenate(cols))
        return None if stray is None else self._farthest(np.unique(self.edges[cut[stray]]), dist)

    def _triple_points(self, labels, dist, samples):
        """Three cells must meet at one point: their faces form one edge-connected cluster."""
        lf = labels[self.faces]
        distinct = (lf[:, 0] != lf[:, 1]) & (lf[:, 1] != lf[:, 2]) & (lf[:, 0] != lf[:, 2])
        tri = np.flatnonzero(distinct)
        if not len(tri):
            return None
        key = np.sort(lf[tri], axis=1)
        index = np.full(len(self.faces), -1)
        index[tri] = np.arange(len(tri))
        a, b = index[self.face_pairs[:, 0]], index[self.face_pairs[:, 1]]
        ok = (a >= 0) & (b >= 0)
        a, b = a[ok], b[ok]
        same = np.all(key[a] == key[b], axis=1)
        stray = _stray_cluster(key, a[same], b[same])
        return None if stray is None else self._farthest(np.unique(self.faces[tri[stray]]), dist)


def _stray_cluster(key: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray | None:
    """Items grouped by ``key`` rows and joined by the (rows, cols) links: for the first group in
    several connected pieces, the items outside its first piece; None when every group is one."""
    n = len(key)
    g = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    _, comp = connected_components(g, directed=False)
    group = np.unique(key, axis=0, return_inverse=True)[1].reshape(-1)
    pieces = np.bincount(np.unique(np.stack([group, comp], 1), axis=0)[:, 0])
    bad = np.flatnonzero(pieces > 1)
    if not len(bad):
        return None
    mine = np.flatnonzero(group == bad[0])
    return mine[comp[mine] != comp[mine[0]]]


def _flipped_to_delaunay(out: TriangleMesh, source: TriangleMesh) -> TriangleMesh:
    """``out`` with its non-Delaunay edges flipped, when that is still a valid mesh like it."""
    from .. import operators

    tri = operators.intrinsic_triangulation(out, tufted=False, mollify=0.0)
    if tri.flips == 0:
        return out
    flipped = _valid_like(out.vertices, tri.faces, source)
    return out if flipped is None else flipped


def _valid_like(vertices: np.ndarray, faces: np.ndarray, source: TriangleMesh) -> TriangleMesh | None:
    """The mesh, when it is a manifold, oriented, non-degenerate surface with the source's topology."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", GeodesiaWarning)
            out = TriangleMesh(vertices, faces)
    except (InputError, GeodesiaWarning):
        return None
    if not (out.is_manifold and out.is_consistently_oriented) or len(out.unreferenced_vertices):
        return None
    if (out.euler_characteristic != source.euler_characteristic
            or len(out.boundary_loops) != len(source.boundary_loops) or out.n_components != source.n_components
            or len(out.degenerate_faces)):
        return None
    return out


def _dual(mesh: TriangleMesh, labels: np.ndarray, samples: np.ndarray) -> TriangleMesh | None:
    """The Delaunay triangles (one per triple of cells), or None when they do not form a surface
    like the input."""
    lf = labels[np.asarray(mesh.faces)]
    distinct = (lf[:, 0] != lf[:, 1]) & (lf[:, 1] != lf[:, 2]) & (lf[:, 0] != lf[:, 2])
    tris = lf[distinct]
    if not len(tris):
        return None
    _, first = np.unique(np.sort(tris, axis=1), axis=0, return_index=True)
    return _valid_like(mesh.vertices[samples], tris[np.sort(first)], mesh)
