"""Graph distances: Dijkstra's algorithm on the edge graph of the mesh.

The graph distance is the length of the shortest path *along edges*. It is an upper bound of the
geodesic distance that does **not** converge to it under refinement: on a regular grid the edge
directions bias the metric (the "pernicious test case" of the MIT lecture, seed 000). Use it as a
fast, robust baseline or initial guess; it works on any mesh, manifold or not.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from ..errors import InputError
from ..mesh import TriangleMesh
from ..points import PointSet, SurfacePoints, as_points
from ..results import Path, PropagationResult
from ._front import check_edge_lengths, corner_sq_distances, front_args, in_face_sq_distances

__all__ = ["GraphSolver"]

class GraphSolver:
    """Dijkstra distances on the edge graph, weighted by edge lengths.

    Parameters
    ----------
    mesh : TriangleMesh
        Any mesh (non-manifold, several components and unreferenced vertices are fine).
    edge_lengths : (n_edges,) array, optional
        Another metric on the same connectivity (e.g. lengths scaled by a cost W); default the
        mesh's Euclidean edge lengths.

    Notes
    -----
    Dijkstra (1959) with a binary heap: O((n + E) log n) per query, in C++ without the GIL.
    A face-point source reaches its face's three corners by straight segments inside the face.
    Graph distances over-estimate geodesic distances and do not converge under refinement.

    Examples
    --------
    >>> import geodesia as gd
    >>> mesh = gd.examples.plane_grid(3, 3)
    >>> gd.GraphSolver(mesh).distance(0)[8]   # Manhattan-like along grid edges and diagonals
    1.4142135623730951
    """

    def __init__(self, mesh: TriangleMesh, *, edge_lengths: Any = None):
        if not isinstance(mesh, TriangleMesh):
            raise InputError(f"GraphSolver: mesh must be a TriangleMesh; got {type(mesh).__name__}")
        self.mesh = mesh
        # In the mesh's own numbering: renumbering for locality (as the other fronts do) made a
        # search 0.83-0.96x as long but the first one on a mesh 4x (armadillo: 27 -> 110 ms).
        self._lengths = check_edge_lengths(mesh, edge_lengths, "GraphSolver")
        if edge_lengths is None:
            self._graph = mesh.edge_graph
        else:
            self._graph = _core.EdgeGraph(mesh.connectivity, self._lengths)
        self.last_visited = 0  # vertices settled by the last query

    # -------------------------------------------------------------- queries
    def propagate(self, sources: Any, *, max_distance: float | None = None, targets: Any = None) -> PropagationResult:
        """Distances, nearest-source labels and the shortest-path tree from ``sources``.

        With ``targets``, the search stops once they are all settled: vertices not settled by then
        get ``inf``. With ``max_distance``, vertices farther than it get ``inf``.
        """
        dist, pred, label = self._run(sources, max_distance, targets, "GraphSolver.propagate")
        result = PropagationResult(dist, label.astype(np.int64), pred.astype(np.int64))
        for a in (result.distance, result.nearest_source, result.predecessor):
            a.flags.writeable = False
        return result

    def distance(self, sources: Any, *, max_distance: float | None = None, targets: Any = None) -> np.ndarray:
        """(n_vertices,) graph distance to the nearest source; inf where unreachable."""
        return self._run(sources, max_distance, targets, "GraphSolver.distance")[0]

    def distance_between(self, source: Any, target: Any, *, heuristic: Any = None) -> float:
        """Graph distance from ``source`` to one ``target`` (vertex or `SurfacePoint`), stopping early.

        ``heuristic``: None (plain Dijkstra), ``"euclidean"`` or a `LandmarkIndex` built with
        ``method="graph"``: A* ordering by distance + lower bound, same answer, fewer vertices
        visited (``solver.last_visited``).
        """
        where = "GraphSolver.distance_between"
        dist = self._run(source, None, target, where, heuristic)[0]
        return _value_at(self.mesh, self._lengths, dist, target, where)

    def _run(self, sources: Any, max_distance: Any, targets: Any, where: str, heuristic: Any = None):
        args = front_args(self.mesh, None, self._lengths, sources, max_distance, targets, heuristic, where)
        dist, pred, label, settled = self._graph.dijkstra(*args)
        self.last_visited = int(settled)
        return dist, pred, label

    def path(self, source: Any, target: Any) -> Path:
        """The shortest edge path from ``source`` to ``target`` (vertices or surface points)."""
        where = "GraphSolver.path"
        src = as_points(self.mesh, source, where, name="source")
        dst = as_points(self.mesh, target, where, name="target")
        if len(src) != 1 or len(dst) != 1:
            raise InputError(f"{where}: source and target must be single points; got {len(src)} and {len(dst)}")
        result = self.propagate(source, targets=target)
        return _backtrack(self.mesh, self._lengths, src, dst, result, where)

    # -------------------------------------------------------------- helpers
def _value_at(mesh: TriangleMesh, lengths: np.ndarray, dist: np.ndarray, target: Any, where: str) -> float:
    """A vertex field's value at one target point: the vertex's, or the best corner plus its
    straight in-face distance in the metric of ``lengths`` (the graph and fast-marching notion of
    reaching a face point)."""
    pts = as_points(mesh, target, where, name="target")
    if pts.is_vertex[0]:
        return float(dist[pts.vertex[0]])
    corners = mesh.faces[pts.face[0]]
    seg = np.sqrt(corner_sq_distances(mesh, lengths, pts.face[:1], pts.bary[:1])[0])
    return float(np.min(dist[corners] + seg))


def _backtrack(mesh: TriangleMesh, lengths: np.ndarray, src: PointSet, dst: PointSet, result: PropagationResult,
               where: str) -> Path:
    """The edge path to ``dst`` down the shortest-path tree; in-face segments measured in the
    metric of ``lengths`` (as the search's seeds are)."""
    src_pos = src.positions(mesh)[0]
    dst_pos = dst.positions(mesh)[0]
    # Candidate endings: the target vertex itself, or a corner of the target's face plus a segment.
    if dst.is_vertex[0]:
        ends = [(float(result.distance[dst.vertex[0]]), int(dst.vertex[0]))]
    else:
        corners = mesh.faces[dst.face[0]]
        seg = np.sqrt(corner_sq_distances(mesh, lengths, dst.face[:1], dst.bary[:1])[0])
        ends = [(float(result.distance[c] + s), int(c)) for c, s in zip(corners, seg)]
    best_length, end_vertex = min(ends)
    # Two points in one face are joined by the straight segment inside it.
    if not src.is_vertex[0] and not dst.is_vertex[0] and src.face[0] == dst.face[0]:
        direct = float(np.sqrt(in_face_sq_distances(mesh, lengths, dst.face[:1], src.bary[:1], dst.bary[:1])[0]))
        if direct <= best_length:
            return _make_path(mesh, [src_pos, dst_pos], [src, dst], direct)
    if not np.isfinite(best_length):
        raise InputError(f"{where}: target is not reachable from source (different components)")
    chain = [end_vertex]
    while result.predecessor[chain[-1]] >= 0:
        chain.append(int(result.predecessor[chain[-1]]))
    chain.reverse()
    pieces: list[PointSet] = []
    positions: list[np.ndarray] = []
    if not src.is_vertex[0]:
        pieces.append(src)
        positions.append(src_pos)
    chain_points = as_points(mesh, np.array(chain, dtype=np.int64), where)
    pieces.append(chain_points)
    positions.extend(mesh.vertices[chain])
    if not dst.is_vertex[0]:
        pieces.append(dst)
        positions.append(dst_pos)
    return _make_path(mesh, positions, pieces, best_length)


def _make_path(mesh: TriangleMesh, positions, pieces: list[PointSet], length: float) -> Path:
    pts = np.array(positions, dtype=np.float64).reshape(-1, 3)
    faces = np.concatenate([p.as_surface_points(mesh).faces for p in pieces])
    bary = np.concatenate([p.as_surface_points(mesh).barycentric for p in pieces])
    pts.flags.writeable = False
    return Path(points=pts, surface_points=SurfacePoints(faces, bary), length=float(length), closed=False)
