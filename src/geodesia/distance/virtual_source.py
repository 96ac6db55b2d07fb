"""Virtual source propagation (Trettner, Bommes & Kobbelt, "Geodesic Distance Computation via
Virtual Source Propagation", SGP 2021).

A label-correcting front over faces: every face keeps one virtual source, the unfolded last
bending point of its path, and the distance travelled to it; stepping into a neighbour keeps the
source while it stays visible through the shared edge (tested with a probe point inside the new
face), and otherwise bends at that edge's endpoint, which becomes the new source. Approximate,
close to exact in practice, and about as fast as a Dijkstra over faces.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from ..errors import InputError
from ..mesh import TriangleMesh
from ..points import as_points
from ..results import PropagationResult
from ._front import check_max_distance, corner_sq_distances, front_lengths

__all__ = ["VirtualSourceSolver"]


class VirtualSourceSolver:
    """Geodesic distance by virtual source propagation.

    Parameters
    ----------
    mesh : TriangleMesh
        Any mesh; boundary edges stop the front, non-manifold edges pass it to every other face.
    edge_lengths : (n_edges,) array, optional
        Another metric on the same connectivity; default the mesh's edge lengths.

    Notes
    -----
    Label-correcting over faces (a face may improve more than once), O(m log m) in practice, in
    C++ without the GIL. The probe weights are the published ones. ``solver.last_expansions``
    counts face expansions of the last query.

    Examples
    --------
    >>> import geodesia as gd
    >>> mesh = gd.examples.plane_grid(21, 21, jitter=0.3)
    >>> d = gd.VirtualSourceSolver(mesh).distance(0)
    >>> bool(abs(d - mesh.analytic_distance(0)).max() < 1e-9)   # exact on a flat mesh
    True
    """

    def __init__(self, mesh: TriangleMesh, *, edge_lengths: Any = None):
        if not isinstance(mesh, TriangleMesh):
            raise InputError(f"VirtualSourceSolver: mesh must be a TriangleMesh; got {type(mesh).__name__}")
        self.mesh = mesh
        _, self._lengths = front_lengths(mesh, edge_lengths, "VirtualSourceSolver")
        self._order = mesh._local_order  # the front runs on the mesh renumbered for cache locality
        self._vm = _core.VirtualSourceMesh(self._order.inner.connectivity, self._lengths)
        self.last_expansions = 0

    def propagate(self, sources: Any, *, max_distance: float | None = None) -> PropagationResult:
        """Distances and nearest-source labels (``predecessor`` is -1: no tree is kept)."""
        dist, label = self._run(sources, max_distance, "VirtualSourceSolver.propagate")
        result = PropagationResult(dist, label.astype(np.int64), np.full(len(dist), -1, dtype=np.int64))
        for a in (result.distance, result.nearest_source, result.predecessor):
            a.flags.writeable = False
        return result

    def distance(self, sources: Any, *, max_distance: float | None = None) -> np.ndarray:
        """(n_vertices,) distance to the nearest source; inf where unreachable or beyond max_distance."""
        return self._run(sources, max_distance, "VirtualSourceSolver.distance")[0]

    def _run(self, sources: Any, max_distance: Any, where: str):
        pts = self._order.points(as_points(self.mesh, sources, where))
        limit = check_max_distance(max_distance, where)
        faces, sq, labels, lonely = self._seeds(pts)
        dist, label, expansions = self._vm.run(faces, sq, labels, limit)
        self.last_expansions = int(expansions)
        dist[lonely] = 0.0  # unreferenced vertex sources
        label[lonely] = np.flatnonzero(pts.is_vertex)[np.isin(pts.vertex[pts.is_vertex], lonely)][:len(lonely)] \
            if len(lonely) else label[lonely]
        return self._order.field(dist), self._order.field(label)

    def _seeds(self, pts):
        """Each vertex source seeds its incident faces; a face point its own face (inner numbering)."""
        mesh = self._order.inner
        c = mesh.connectivity
        offsets, incident = np.asarray(c.vertex_face_offsets), np.asarray(c.vertex_faces)
        faces, bary, labels, lonely = [], [], [], []
        for k, (v, f, b) in enumerate(zip(pts.vertex, pts.face, pts.bary)):
            around = incident[offsets[v]:offsets[v + 1]] if v >= 0 else np.array([f])
            if v >= 0 and len(around) == 0:
                lonely.append(int(v))
                continue
            faces.append(around)
            bary.append((mesh.faces[around] == v).astype(float) if v >= 0 else b[None])
            labels.append(np.full(len(around), k))
        if not faces:
            return np.zeros(0, np.int32), np.zeros((0, 3)), np.zeros(0, np.int32), np.array(lonely, np.int64)
        faces = np.concatenate(faces)
        # Squared corner distances in the solver's metric (its edge lengths, not the embedding).
        sq = corner_sq_distances(mesh, self._lengths, faces, np.concatenate(bary))
        return faces.astype(np.int32), sq, np.concatenate(labels).astype(np.int32), np.array(lonely, np.int64)
