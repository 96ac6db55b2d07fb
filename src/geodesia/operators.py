"""Discrete differential operators on triangle meshes, from edge lengths alone (scipy.sparse).

Every function takes a face list ``faces`` (F, 3) and per-face side lengths ``lengths`` (F, 3),
``lengths[f, i]`` being the side from corner i to corner i + 1, so the operators work unchanged on
intrinsic triangulations. `intrinsic_triangulation(mesh)` gives those arrays for the intrinsic
Delaunay triangulation of a mesh (or of its tufted cover); `mesh_arrays(mesh)` for the mesh itself.

Conventions: ``L`` is the positive semi-definite cotan Laplacian (``L = Gᵀ A G``, ``xᵀLx`` is the
Dirichlet energy of the piecewise-linear function x); ``G`` maps vertex values to per-face
gradients in each face's own 2D frame (corner 0 at the origin, corner 1 on +x, corner 2 above);
``divergence = Gᵀ A`` is the integrated divergence, so that ``L = divergence @ G``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from . import _core
from .errors import InputError
from .mesh import TriangleMesh

__all__ = [
    "Triangulation", "mesh_arrays", "intrinsic_triangulation", "face_areas", "cotangents",
    "cotan_laplacian", "lumped_mass", "mass_matrix", "scaled_plus_diagonal", "hat_gradients", "gradient", "divergence", "laplacian",
    "face_layout",
]


@dataclass(frozen=True, eq=False)
class Triangulation:
    """Faces and side lengths of a (possibly intrinsic) triangulation of ``n_vertices`` vertices.

    ``weight`` scales integrals: 1 for the mesh itself, ½ for a tufted cover (every face twice).
    """

    faces: np.ndarray  # (F, 3) int
    lengths: np.ndarray  # (F, 3) float, lengths[f, i] = |corner i -> corner i+1|
    n_vertices: int
    weight: float = 1.0
    flips: int = 0
    mollification: float = 0.0


def mesh_arrays(mesh: TriangleMesh) -> Triangulation:
    """The mesh's own faces and side lengths."""
    lengths = np.asarray(mesh.edge_lengths)[np.asarray(mesh.face_edges)]
    return Triangulation(np.asarray(mesh.faces), lengths, mesh.n_vertices)


def intrinsic_triangulation(mesh: TriangleMesh, *, tufted: bool | None = None, mollify: float = 1e-5,
                            tolerance: float = 1e-6) -> Triangulation:
    """The intrinsic Delaunay triangulation of ``mesh`` (edge flips in C++), after mollification.

    Parameters
    ----------
    tufted : bool or None
        Use the tufted cover (Sharp & Crane 2020). None: only when the mesh is not an edge-manifold,
        consistently oriented mesh, where the cover is the only valid choice.
    mollify : float
        δ as a fraction of the mean edge length: every length grows by the smallest ε making
        each triangle satisfy ℓ_i + ℓ_j ≥ ℓ_k + δ, so zero-area faces become usable.
    tolerance : float
        An edge is flipped when cot α + cot β < −tolerance.

    Notes
    -----
    Bobenko & Springborn 2007; Fisher et al. 2007. The flips terminate; a few per edge in practice.
    """
    mesh.require_positive_edges("intrinsic_triangulation")
    if tufted is None:
        tufted = not (mesh.is_edge_manifold and mesh.is_consistently_oriented)
    delta = float(mollify) * mesh.mean_edge_length
    faces, lengths, _twin, flips, eps = _core.intrinsic_delaunay(
        mesh.connectivity, np.ascontiguousarray(mesh.edge_lengths, dtype=np.float64), bool(tufted), delta,
        float(tolerance), 2**62)
    return Triangulation(faces, lengths, mesh.n_vertices, 0.5 if tufted else 1.0, int(flips), float(eps))


def _check(faces: np.ndarray, lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    faces = np.asarray(faces)
    lengths = np.asarray(lengths, dtype=np.float64)
    if faces.ndim != 2 or faces.shape[1] != 3 or lengths.shape != faces.shape:
        raise InputError(f"operators: faces and lengths must both have shape (F, 3); got {faces.shape} and {lengths.shape}")
    return faces, lengths


def face_areas(lengths: np.ndarray) -> np.ndarray:
    """(F,) areas by Kahan's numerically stable Heron formula (0 for violated triangle inequality)."""
    lengths = np.asarray(lengths, dtype=np.float64)
    l0, l1, l2 = lengths[:, 0], lengths[:, 1], lengths[:, 2]
    low, high = np.minimum(l0, l1), np.maximum(l0, l1)  # a sorting network: twice np.sort's speed
    c, mid = np.minimum(low, l2), np.maximum(low, l2)
    b, a = np.minimum(high, mid), np.maximum(high, mid)  # a ≥ b ≥ c
    prod = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c))
    return 0.25 * np.sqrt(np.maximum(prod, 0.0))


def cotangents(lengths: np.ndarray) -> np.ndarray:
    """(F, 3) cotangent of the angle at each corner (0 on zero-area faces)."""
    lengths = np.asarray(lengths, dtype=np.float64)
    area = face_areas(lengths)
    l2 = lengths**2
    out = np.zeros_like(lengths)
    ok = area > 0
    for i in range(3):
        # corner i sits between sides i (to i+1) and i-1 (from i-1); it faces side i+1.
        adjacent = l2[:, i] + l2[:, (i + 2) % 3] - l2[:, (i + 1) % 3]
        out[ok, i] = adjacent[ok] / (4 * area[ok])
    return out


def cotan_laplacian(faces: np.ndarray, lengths: np.ndarray, n_vertices: int, weight: float = 1.0) -> sp.csr_matrix:
    """(n, n) PSD cotan Laplacian: L_ij = −½(cot α_ij + cot β_ij), rows summing to 0.

    Canonical CSR with every diagonal entry stored, assembled in C++ in one counting pass by row
    (3–5× scipy's triplet assembly). Zero-area faces add nothing."""
    faces, lengths = _check(faces, lengths)
    n = int(n_vertices)
    if n < 0:
        raise InputError(f"operators: n_vertices must be >= 0; got {n_vertices!r}")
    if not np.issubdtype(faces.dtype, np.integer) and len(faces):
        raise InputError(f"operators: faces must hold integer vertex indices; got dtype {faces.dtype}")
    try:
        indptr, indices, data = _core.cotan_laplacian_csr(np.ascontiguousarray(faces, dtype=np.int64),
                                                          np.ascontiguousarray(lengths), n, float(weight))
    except ValueError as exc:  # the core's own checks: an index out of range, a bad length
        raise InputError(f"operators.cotan_laplacian: {exc}") from None
    return sp.csr_matrix((data, indices, indptr), shape=(n, n))


def scaled_plus_diagonal(L: sp.spmatrix, scale: float, diagonal: np.ndarray) -> sp.csc_matrix:
    """``scale·L + diag(diagonal)`` as CSC for a symmetric ``L``, e.g. the heat matrix M + tL.

    When ``L`` stores every diagonal entry (the cotan Laplacian does) the result takes L's index
    arrays, read as CSC (L is symmetric): two vector operations instead of scipy's sum and
    conversion, and matrices made from one L have the same sparsity pattern (a factorisation
    backend then orders it once)."""
    L = sp.csr_matrix(L)
    diagonal = np.asarray(diagonal, dtype=np.float64)
    rows = np.repeat(np.arange(L.shape[0]), np.diff(L.indptr))
    at = np.flatnonzero(L.indices == rows)
    if len(at) != L.shape[0] or not L.has_canonical_format:
        return (scale * L + sp.diags(diagonal)).tocsc()
    data = scale * L.data
    data[at] += diagonal
    return sp.csc_matrix((data, L.indices, L.indptr), shape=L.shape)


def _definite_shift(L: sp.spmatrix, mass: np.ndarray) -> float:
    """ε for L + ε·diag(mass): positive definite (L's kernel holds the constants) without moving
    a solution measurably — 1e-10 of the ratio of L's mean diagonal to the mean mass."""
    return 1e-10 * float(L.diagonal().mean()) / max(float(np.mean(mass)), 1e-300)


def lumped_mass(faces: np.ndarray, face_area: np.ndarray, n_vertices: int) -> np.ndarray:
    """(n,) the lumped mass matrix's diagonal: a third of each incident face's area (``face_area``,
    per face, already weighted)."""
    faces = np.asarray(faces)
    return np.bincount(faces.ravel(), weights=np.repeat(np.asarray(face_area, dtype=np.float64) / 3, 3),
                       minlength=int(n_vertices))


def mass_matrix(faces: np.ndarray, lengths: np.ndarray, n_vertices: int, kind: str = "lumped",
                weight: float = 1.0) -> sp.csr_matrix:
    """(n, n) mass matrix: ``"lumped"`` (diagonal, a third of each incident area) or ``"consistent"``
    (the exact Gram matrix of the hat functions: A/6 on the diagonal, A/12 off it, per face)."""
    faces, lengths = _check(faces, lengths)
    area = weight * face_areas(lengths)
    n = int(n_vertices)
    if kind == "lumped":
        return sp.diags(lumped_mass(faces, area, n)).tocsr()
    if kind == "consistent":
        rows = np.repeat(faces, 3, axis=1).ravel()
        cols = np.tile(faces, (1, 3)).ravel()
        vals = np.where(rows == cols, 1 / 6, 1 / 12) * np.repeat(area, 9)
        return sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    raise InputError(f"mass_matrix: kind must be 'lumped' or 'consistent'; got {kind!r}")


def face_layout(lengths: np.ndarray) -> np.ndarray:
    """(F, 3, 2) corner positions of each face in its own frame: corner 0 at 0, corner 1 on +x."""
    lengths = np.asarray(lengths, dtype=np.float64)
    l0, l1, l2 = lengths[:, 0], lengths[:, 1], lengths[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(l0 > 0, (l0**2 + l2**2 - l1**2) / (2 * l0), 0.0)
    y = np.sqrt(np.maximum(l2**2 - x**2, 0.0))
    out = np.zeros((len(lengths), 3, 2))
    out[:, 1, 0] = l0
    out[:, 2, 0] = x
    out[:, 2, 1] = y
    return out


def hat_gradients(lengths: np.ndarray) -> np.ndarray:
    """(F, 3, 2) gradient of each corner's hat function in its face's 2D frame.

    ∇φ_i = J(p_{i+2} − p_{i+1}) / 2A with J the quarter turn; zero on zero-area faces.
    """
    lengths = np.asarray(lengths, dtype=np.float64)
    p = face_layout(lengths)
    area = face_areas(lengths)
    inv = np.divide(1.0, 2 * area, out=np.zeros_like(area), where=area > 0)
    out = np.empty((len(lengths), 3, 2))
    for i in range(3):
        e = p[:, (i + 2) % 3] - p[:, (i + 1) % 3]
        out[:, i, 0] = -e[:, 1] * inv
        out[:, i, 1] = e[:, 0] * inv
    return out


def gradient(faces: np.ndarray, lengths: np.ndarray, n_vertices: int) -> sp.csr_matrix:
    """(2F, n) gradient of piecewise-linear functions, per face in its 2D frame (rows 2f, 2f+1)."""
    faces, lengths = _check(faces, lengths)
    g = hat_gradients(lengths)  # (F, 3, 2)
    rows = np.stack([2 * np.arange(len(faces)), 2 * np.arange(len(faces)) + 1], 1)  # (F, 2)
    rows = np.broadcast_to(rows[:, None, :], g.shape)
    cols = np.broadcast_to(faces[:, :, None], g.shape)
    return sp.csr_matrix((g.ravel(), (rows.ravel(), cols.ravel())), shape=(2 * len(faces), int(n_vertices)))


def divergence(faces: np.ndarray, lengths: np.ndarray, n_vertices: int, weight: float = 1.0) -> sp.csr_matrix:
    """(n, 2F) integrated divergence ``Gᵀ A`` of per-face vectors (same frames as `gradient`)."""
    g = gradient(faces, lengths, n_vertices)
    area = weight * np.repeat(face_areas(np.asarray(lengths, dtype=np.float64)), 2)
    return (g.T @ sp.diags(area)).tocsr()


def laplacian(mesh: TriangleMesh, kind: str = "intrinsic_delaunay") -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """``(L, M)``: cotan Laplacian and lumped mass of ``mesh``.

    ``kind="cotan"`` uses the mesh's own triangles; ``"intrinsic_delaunay"`` (default) its intrinsic
    Delaunay triangulation (non-negative weights, tufted cover on non-manifold meshes).
    """
    tri = _triangulation(mesh, kind)
    return (cotan_laplacian(tri.faces, tri.lengths, tri.n_vertices, tri.weight),
            mass_matrix(tri.faces, tri.lengths, tri.n_vertices, weight=tri.weight))


def referenced_numbering(mesh: TriangleMesh, faces: np.ndarray):
    """(active, index, faces renumbered): operators on referenced vertices only (unreferenced ones
    would make the matrices singular); ``index`` maps a vertex to its row, -1 if unreferenced."""
    active = np.flatnonzero(np.asarray(mesh.vertex_components) >= 0)
    index = np.full(mesh.n_vertices, -1, dtype=np.int64)
    index[active] = np.arange(len(active))
    return active, index, index[faces]


def _triangulation(mesh: TriangleMesh, kind: str) -> Triangulation:
    mesh.require_positive_edges("laplacian")
    if kind == "cotan":
        return mesh_arrays(mesh)
    if kind == "intrinsic_delaunay":
        return intrinsic_triangulation(mesh)
    raise InputError(f"laplacian: kind must be 'intrinsic_delaunay' or 'cotan'; got {kind!r}")
