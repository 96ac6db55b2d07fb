"""Geodesic Voronoi diagrams on surfaces (Peyré & Cohen §4.1): cells, their boundaries, adjacency."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from ..mesh import TriangleMesh
from ..points import as_points
from ._solvers import make_solver, supports_max_distance

__all__ = ["VoronoiDiagram", "voronoi"]


@dataclass(frozen=True, eq=False)
class VoronoiDiagram:
    """A geodesic Voronoi diagram.

    Attributes
    ----------
    labels : (n,) index of the nearest seed per vertex (-1 where no seed reaches).
    distance : (n,) distance to the nearest seed.
    boundaries : dict mapping a seed pair (i, j), i < j, to its boundary as (k, 2, 3) segments: the
        zero set of d_i − d_j inside each face where both seeds compete, clipped where a third is nearer.
    adjacency : (s, s) sparse boolean matrix: cells sharing a boundary.
    """

    labels: np.ndarray
    distance: np.ndarray
    boundaries: dict
    adjacency: sp.csr_matrix

    def boundary_polylines(self) -> dict:
        """The boundary of each adjacent pair chained into polylines ((k, 3) point arrays)."""
        return {pair: _polylines(segs) for pair, segs in self.boundaries.items()}


def voronoi(mesh: TriangleMesh, seeds: Any, method: str = "fast_marching", **options: Any) -> VoronoiDiagram:
    """Geodesic Voronoi diagram of ``seeds`` (vertices and/or surface points).

    Labels and distances come from one multi-source propagation; the boundaries need each
    competing seed's own distance on the faces where cells meet, computed by one local propagation
    per seed bounded by its cell's radius plus two edge lengths (so the total work stays O(n)).
    Any method works; those without ``max_distance`` (heat) run full single-source solves.
    """
    where = "voronoi"
    pts = as_points(mesh, seeds, where, name="seeds")
    solver = make_solver(mesh, method, where, **options)
    if not hasattr(solver, "propagate"):
        raise InputError(f"{where}: method {method!r} gives no nearest-seed labels; use graph, fast_marching "
                         "or virtual_source")
    result = solver.propagate(seeds)
    labels, dist = np.asarray(result.nearest_source), np.asarray(result.distance)
    k = len(pts)
    faces = mesh.faces
    lab = labels[faces]
    boundary = np.flatnonzero(np.any(lab != lab[:, :1], axis=1) & np.all(lab >= 0, axis=1))
    # Each competing seed's distance at the corners of the boundary faces.
    involved = np.unique(lab[boundary])
    margin = 2 * float(np.max(mesh.edge_lengths))
    per_seed: dict[int, np.ndarray] = {}
    for i in involved:
        seed = _single(pts, int(i))
        if supports_max_distance(solver):
            radius = float(dist[labels == i].max()) + margin
            per_seed[int(i)] = solver.distance(seed, max_distance=radius)
        else:
            per_seed[int(i)] = solver.distance(seed)
    segments: dict[tuple[int, int], list[np.ndarray]] = {}
    for f in boundary:
        present = sorted(set(lab[f].tolist()))
        corner_pos = mesh.vertices[faces[f]]
        for a_i in range(len(present)):
            for b_i in range(a_i + 1, len(present)):
                a, b = present[a_i], present[b_i]
                da, db = per_seed[a][faces[f]], per_seed[b][faces[f]]
                if not (np.all(np.isfinite(da)) and np.all(np.isfinite(db))):
                    continue
                seg = _zero_set(da - db)
                for c in present:  # keep only where no third seed is nearer
                    if seg is None or c in (a, b):
                        continue
                    seg = _clip(seg, da - per_seed[c][faces[f]])  # on the segment da = db
                if seg is not None:
                    segments.setdefault((a, b), []).append(seg @ corner_pos)
    boundaries = {key: np.array(v) for key, v in segments.items()}
    rows = [a for a, _ in boundaries] + [b for _, b in boundaries]
    cols = [b for _, b in boundaries] + [a for a, _ in boundaries]
    adjacency = sp.csr_matrix((np.ones(len(rows), dtype=bool), (rows, cols)), shape=(k, k))
    for a in (labels, dist):
        a.flags.writeable = False
    return VoronoiDiagram(labels, dist, boundaries, adjacency)


def _single(pts, i: int):
    from ..points import SurfacePoint

    if pts.is_vertex[i]:
        return int(pts.vertex[i])
    return SurfacePoint(int(pts.face[i]), pts.bary[i])


def _zero_set(values: np.ndarray) -> np.ndarray | None:
    """Barycentric coordinates (2, 3) of the segment where the linear function with corner values
    ``values`` vanishes in the triangle, or None when it does not cross it."""
    ends = []
    for i in range(3):
        j = (i + 1) % 3
        vi, vj = values[i], values[j]
        if vi == vj or (vi > 0) == (vj > 0) and vi != 0:
            continue
        t = vi / (vi - vj)
        if 0 <= t < 1:
            b = np.zeros(3)
            b[i], b[j] = 1 - t, t
            ends.append(b)
    return np.array(ends[:2]) if len(ends) >= 2 else None


def _clip(seg: np.ndarray, g: np.ndarray) -> np.ndarray | None:
    """The part of the segment (barycentric ends) where the linear function ``g`` is <= 0."""
    ga, gb = seg @ g
    if ga <= 0 and gb <= 0:
        return seg
    if ga > 0 and gb > 0:
        return None
    t = ga / (ga - gb)
    cut = seg[0] + t * (seg[1] - seg[0])
    return np.array([seg[0], cut]) if ga <= 0 else np.array([cut, seg[1]])


def _polylines(segments: np.ndarray, decimals: int = 9) -> list[np.ndarray]:
    """Chain segments that share endpoints into polylines."""
    key = lambda p: tuple(np.round(p, decimals))  # noqa: E731
    ends: dict[tuple, list[int]] = {}
    for i, (a, b) in enumerate(segments):
        ends.setdefault(key(a), []).append(i)
        ends.setdefault(key(b), []).append(i)
    used = np.zeros(len(segments), dtype=bool)
    lines = []
    for start in range(len(segments)):
        if used[start]:
            continue
        used[start] = True
        line = [segments[start][0], segments[start][1]]
        for forward in (True, False):
            while True:
                tip = line[-1] if forward else line[0]
                nxt = next((j for j in ends.get(key(tip), []) if not used[j]), None)
                if nxt is None:
                    break
                used[nxt] = True
                a, b = segments[nxt]
                other = b if key(a) == key(tip) else a
                if forward:
                    line.append(other)
                else:
                    line.insert(0, other)
        lines.append(np.array(line))
    return lines
