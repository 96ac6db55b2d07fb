"""The cut locus of a distance field: where the distance stops being smooth (its ridges).

On a piecewise-linear field, an interior edge is on the cut locus when the distance increases
towards it from both faces and the gradient turns by more than ``angle`` there: two families of
shortest paths meet. Works with any field (exact, fast marching, heat, virtual sources).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..mesh import TriangleMesh

__all__ = ["cut_locus"]


def _face_gradients(mesh: TriangleMesh, f: np.ndarray) -> np.ndarray:
    v = mesh.vertices
    p0, p1, p2 = (v[mesh.faces[:, i]] for i in range(3))
    n = np.cross(p1 - p0, p2 - p0)
    nn = np.einsum("ij,ij->i", n, n)
    inv = np.divide(1.0, nn, out=np.zeros_like(nn), where=nn > 0)[:, None]
    g = np.zeros((mesh.n_faces, 3))
    for i, (a, b) in enumerate(((p1, p2), (p2, p0), (p0, p1))):  # edge opposite corner i
        g += f[mesh.faces[:, i]][:, None] * np.cross(n, b - a) * inv
    return g


def cut_locus(mesh: TriangleMesh, field: Any, *, angle: float = 30.0) -> np.ndarray:
    """Edges of the cut locus of ``field`` as (k, 2, 3) segments (also see `cut_locus_edges`).

    ``angle`` (degrees): the least turn of the gradient across an edge that counts as a kink.
    """
    return mesh.vertices[mesh.edges[cut_locus_edges(mesh, field, angle=angle)]]


def cut_locus_edges(mesh: TriangleMesh, field: Any, *, angle: float = 30.0) -> np.ndarray:
    """Indices of the interior edges on the cut locus of ``field`` (see `cut_locus`)."""
    f = np.asarray(field, dtype=np.float64)
    if f.shape != (mesh.n_vertices,):
        raise InputError(f"cut_locus: field must have shape ({mesh.n_vertices},); got {f.shape}")
    g = _face_gradients(mesh, np.where(np.isfinite(f), f, 0.0))
    ef = np.asarray(mesh.edge_faces)
    interior = np.flatnonzero((ef[:, 1] >= 0) & (np.asarray(mesh.edge_face_counts) == 2))
    e = np.asarray(mesh.edges)[interior]
    fa, fb = ef[interior, 0], ef[interior, 1]
    finite = np.all(np.isfinite(f[mesh.faces[fa]]), axis=1) & np.all(np.isfinite(f[mesh.faces[fb]]), axis=1)
    v = mesh.vertices
    mid = 0.5 * (v[e[:, 0]] + v[e[:, 1]])
    # Direction from each face's centroid towards the edge: distance must grow towards it from both.
    ca = v[mesh.faces[fa]].mean(axis=1)
    cb = v[mesh.faces[fb]].mean(axis=1)
    up_a = np.einsum("ij,ij->i", g[fa], mid - ca) > 0
    up_b = np.einsum("ij,ij->i", g[fb], mid - cb) > 0
    na, nb = np.linalg.norm(g[fa], axis=1), np.linalg.norm(g[fb], axis=1)
    cos = np.einsum("ij,ij->i", g[fa], g[fb]) / np.maximum(na * nb, 1e-300)
    kink = cos < np.cos(np.radians(angle))
    return interior[finite & up_a & up_b & kink]
