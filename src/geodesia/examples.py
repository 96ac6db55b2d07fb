"""Procedural meshes with known geodesics, the oracles every method is tested against.

Each function returns an `ExampleMesh` (a `TriangleMesh`) whose ``analytic_distance(source)`` gives
the true geodesic distance from a vertex or `SurfacePoint` to every vertex:

- `plane_grid` (optionally jittered) and `obtuse_plane` (long obtuse triangles): flat, exact
  distance = Euclidean.
- `cylinder` (an open prism) and `cone` (a pyramid, apex included): developable, exact distance =
  Euclidean after unrolling, taking the shorter way around.
- `plane_with_hole`: a square with a square hole; exact distance = shortest path around the hole.
- `icosphere`: the great-circle distance of the sphere the mesh converges to (a limit, not exact
  on the polyhedron).
- `torus`: no closed form (``analytic_distance`` is None).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from .mesh import TriangleMesh
from .points import as_points

__all__ = ["ExampleMesh", "plane_grid", "obtuse_plane", "plane_with_hole", "cylinder", "cone", "icosphere", "torus", "tetrahedron"]

# A distance oracle maps (mesh, source point as intrinsic data) to distances at all vertices.
Oracle = Callable[["ExampleMesh", np.ndarray], np.ndarray]


class ExampleMesh(TriangleMesh):
    """A `TriangleMesh` with an optional analytic geodesic distance."""

    def __init__(self, vertices: Any, faces: Any, *, name: str, coords: np.ndarray | None = None,
                 oracle: Oracle | None = None, exact: bool = True):
        super().__init__(vertices, faces)
        self.name = name
        self._coords = coords  # per-vertex intrinsic coordinates (unrolled plane), if any
        self._oracle = oracle
        self.analytic_is_exact = exact and oracle is not None

    @property
    def has_analytic_distance(self) -> bool:
        return self._oracle is not None

    def analytic_distance(self, source: Any) -> np.ndarray:
        """True geodesic distance from one vertex or `SurfacePoint` to every vertex.

        Exact on the polyhedron for the plane, hole, cylinder and cone; the smooth sphere's
        great-circle distance for the icosphere (``analytic_is_exact`` is False there).
        """
        if self._oracle is None:
            raise NotImplementedError(f"{self.name}: no analytic geodesic distance is known")
        pts = as_points(self, source, f"{self.name}.analytic_distance", name="source")
        if len(pts) != 1:
            raise ValueError(f"{self.name}.analytic_distance: give one source point; got {len(pts)}")
        return self._oracle(self, self._source_coords(pts))

    def _source_coords(self, pts) -> np.ndarray:
        if self._coords is None:
            return pts.positions(self)[0]
        if pts.is_vertex[0]:
            return self._coords[pts.vertex[0]]
        return pts.bary[0] @ self._face_coords(int(pts.face[0]))

    def _face_coords(self, face: int) -> np.ndarray:
        """Intrinsic coordinates of a face's corners, unwrapped across a seam."""
        return self._coords[self.faces[face]]


def _grid_faces(nx: int, ny: int, wrap_x: bool = False) -> np.ndarray:
    """Two triangles per cell of an (nx, ny) vertex grid (index = j * nx + i), same diagonal everywhere."""
    cols = nx if wrap_x else nx - 1
    i, j = np.meshgrid(np.arange(cols), np.arange(ny - 1), indexing="xy")
    i, j = i.ravel(), j.ravel()
    i1 = (i + 1) % nx
    a, b, c, d = j * nx + i, j * nx + i1, (j + 1) * nx + i1, (j + 1) * nx + i
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def _check_count(value: int, minimum: int, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"examples: {name} must be an integer >= {minimum}; got {value!r}")
    return int(value)


# ---------------------------------------------------------------------- plane
def _euclidean_oracle(mesh: ExampleMesh, p: np.ndarray) -> np.ndarray:
    return np.linalg.norm(mesh._coords - p, axis=1)


def plane_grid(nx: int = 21, ny: int = 21, *, width: float = 1.0, height: float | None = None,
               jitter: float = 0.0, seed: int = 0) -> ExampleMesh:
    """A flat rectangle ``[0, width] × [0, height]`` triangulated on an ``nx × ny`` vertex grid.

    Every cell is split along the same diagonal (the "pernicious" grid on which graph distances
    do not converge). ``jitter`` moves interior vertices randomly by up to that fraction of a cell.
    Exact geodesic distance: Euclidean.
    """
    nx, ny = _check_count(nx, 2, "nx"), _check_count(ny, 2, "ny")
    height = width if height is None else height
    x, y = np.meshgrid(np.linspace(0, width, nx), np.linspace(0, height, ny), indexing="xy")
    xy = np.stack([x.ravel(), y.ravel()], 1)
    if jitter:
        rng = np.random.default_rng(seed)
        cell = np.array([width / (nx - 1), height / (ny - 1)])
        interior = (x.ravel() > 0) & (x.ravel() < width) & (y.ravel() > 0) & (y.ravel() < height)
        xy[interior] += rng.uniform(-0.5, 0.5, (interior.sum(), 2)) * jitter * cell
    vertices = np.hstack([xy, np.zeros((len(xy), 1))])
    return ExampleMesh(vertices, _grid_faces(nx, ny), name="plane_grid", coords=xy, oracle=_euclidean_oracle)


def obtuse_plane(nx: int = 41, ny: int = 60, *, dx: float = 1.0, dy: float = 0.1) -> ExampleMesh:
    """The rectangle [0, (nx − 1)·dx] × [0, (ny − 1)·dy] as a lattice of long obtuse triangles.

    Rows lie dy apart and odd rows are shifted by dx/2 (with extra vertices at both ends, so the
    boundary is straight and the domain convex). With dy ≪ dx every interior triangle has one
    angle near 180° (up to about 169° at the default), the case where a plain Fast Marching update
    degrades to Dijkstra. Exact geodesic distance: Euclidean.
    """
    nx, ny = _check_count(nx, 2, "nx"), _check_count(ny, 2, "ny")
    width = (nx - 1) * dx
    rows, xy = [], []
    for j in range(ny):
        xs = np.arange(nx) * dx if j % 2 == 0 else np.concatenate([[0.0], (np.arange(nx - 1) + 0.5) * dx, [width]])
        rows.append(np.arange(len(xs)) + len(xy))
        xy.extend((x, j * dy) for x in xs)
    xy = np.array(xy)
    faces = []
    for below, above in zip(rows[:-1], rows[1:]):  # zip the two rows together left to right
        i = k = 0
        while i < len(below) - 1 or k < len(above) - 1:
            if k == len(above) - 1 or (i < len(below) - 1 and xy[below[i + 1], 0] <= xy[above[k + 1], 0]):
                faces.append((below[i], below[i + 1], above[k]))
                i += 1
            else:
                faces.append((below[i], above[k + 1], above[k]))
                k += 1
    vertices = np.hstack([xy, np.zeros((len(xy), 1))])
    return ExampleMesh(vertices, np.array(faces), name="obtuse_plane", coords=xy, oracle=_euclidean_oracle)


# ---------------------------------------------------------------------- plane with a hole
def _segment_hits_box_interior(p: np.ndarray, q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """For segments p -> q[k], whether they pass through the open box (lo, hi) (Liang–Barsky)."""
    d = q - p
    t0 = np.zeros(len(q))
    t1 = np.ones(len(q))
    eps = 1e-12 * float(np.max(hi - lo))
    for axis in range(2):
        da = d[:, axis]
        lo_a, hi_a = lo[axis] + eps, hi[axis] - eps
        parallel = np.abs(da) < 1e-300
        inside = (p[axis] > lo_a) & (p[axis] < hi_a)
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (lo_a - p[axis]) / da
            tb = (hi_a - p[axis]) / da
        enter = np.where(parallel, np.where(inside, -np.inf, np.inf), np.minimum(ta, tb))
        leave = np.where(parallel, np.where(inside, np.inf, -np.inf), np.maximum(ta, tb))
        t0 = np.maximum(t0, enter)
        t1 = np.minimum(t1, leave)
    return t0 < t1


def _hole_oracle(lo: np.ndarray, hi: np.ndarray) -> Oracle:
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])

    def visible_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d = np.linalg.norm(b - a, axis=1)
        return np.where(_segment_hits_box_interior(a, b, lo, hi), np.inf, d)

    def oracle(mesh: ExampleMesh, p: np.ndarray) -> np.ndarray:
        # Shortest paths in a polygonal domain bend only at the hole's corners: Dijkstra on the
        # visibility graph {p, 4 corners}, then every vertex takes its best visible node.
        from_p = visible_distance(p, corners)
        between = np.array([visible_distance(c, corners) for c in corners])
        best = from_p.copy()
        for _ in range(4):
            best = np.minimum(best, (best[:, None] + between).min(axis=0))
        q = mesh._coords
        out = visible_distance(p, q)
        for c, dc in zip(corners, best):
            out = np.minimum(out, dc + visible_distance(c, q))
        return out

    return oracle


def plane_with_hole(n: int = 26, *, hole: tuple[float, float] = (0.4, 0.6)) -> ExampleMesh:
    """The unit square on an ``n × n`` vertex grid with the square hole ``hole × hole`` removed.

    The hole's corners must be grid vertices (``hole * (n - 1)`` integers; ``n = 5k + 1`` for the
    default hole). Exact geodesic distance: the shortest path around the hole, from the
    visibility graph of its corners.
    """
    n = _check_count(n, 4, "n")
    steps = np.asarray(hole, float) * (n - 1)
    if not np.allclose(steps, np.round(steps), atol=1e-9):
        raise ValueError(f"plane_with_hole: hole corners {hole} must lie on the grid lines of n={n}")
    grid = plane_grid(n, n)
    xy = grid._coords
    lo, hi = np.array([hole[0]] * 2, float), np.array([hole[1]] * 2, float)
    if not (0 < hole[0] < hole[1] < 1):
        raise ValueError(f"plane_with_hole: hole must satisfy 0 < a < b < 1; got {hole}")
    centroids = xy[grid.faces].mean(axis=1)
    keep = ~np.all((centroids > lo) & (centroids < hi), axis=1)
    faces = grid.faces[keep]
    used = np.unique(faces)
    remap = np.full(grid.n_vertices, -1)
    remap[used] = np.arange(len(used))
    coords = xy[used]
    vertices = np.hstack([coords, np.zeros((len(coords), 1))])
    return ExampleMesh(vertices, remap[faces], name="plane_with_hole", coords=coords, oracle=_hole_oracle(lo, hi))


# ---------------------------------------------------------------------- cylinder (open prism)
class _PeriodicMesh(ExampleMesh):
    """Developable mesh whose unrolled x-coordinate is periodic with ``period``."""

    period: float

    def _face_coords(self, face: int) -> np.ndarray:
        c = self._coords[self.faces[face]].copy()
        span = c[:, 0].max() - c[:, 0].min()
        if span > self.period / 2:  # the face straddles the seam: unwrap its low corners
            c[c[:, 0] < self.period / 2, 0] += self.period
        return c


def _cylinder_oracle(mesh: "_PeriodicMesh", p: np.ndarray) -> np.ndarray:
    q = mesh._coords
    dx = np.abs(q[:, 0] - p[0]) % mesh.period
    dx = np.minimum(dx, mesh.period - dx)
    return np.hypot(dx, q[:, 1] - p[1])


def cylinder(n_around: int = 32, n_height: int = 9, *, radius: float = 1.0, height: float = 2.0) -> ExampleMesh:
    """An open cylinder: the prism on a regular ``n_around``-gon, ``n_height`` rings, two boundary loops.

    Developable: the exact distance is Euclidean in the unrolled strip of width
    ``n_around * chord`` (chord = side of the polygon), the shorter way around.
    """
    n, m = _check_count(n_around, 3, "n_around"), _check_count(n_height, 2, "n_height")
    theta = 2 * np.pi * np.arange(n) / n
    z = np.linspace(0, height, m)
    T, Z = np.meshgrid(theta, z, indexing="xy")
    vertices = np.stack([radius * np.cos(T).ravel(), radius * np.sin(T).ravel(), Z.ravel()], 1)
    chord = 2 * radius * np.sin(np.pi / n)
    K, _ = np.meshgrid(np.arange(n), z, indexing="xy")
    coords = np.stack([K.ravel() * chord, Z.ravel()], 1)
    mesh = _PeriodicMesh.__new__(_PeriodicMesh)
    mesh.period = n * chord
    ExampleMesh.__init__(mesh, vertices, _grid_faces(n, m, wrap_x=True), name="cylinder", coords=coords,
                         oracle=_cylinder_oracle)
    return mesh


# ---------------------------------------------------------------------- cone (pyramid with apex)
class _ConeMesh(ExampleMesh):
    """Pyramid unrolled about its apex: coords are (slant radius r, unrolled angle ψ)."""

    total_angle: float

    def _face_polar(self, face: int) -> np.ndarray:
        """(r, ψ) of a face's corners with ψ unwrapped across the seam."""
        c = self._coords[self.faces[face]].copy()
        psi = c[:, 1]
        ring = c[:, 0] > 0
        if psi[ring].max() - psi[ring].min() > self.total_angle / 2:
            psi[ring & (psi < self.total_angle / 2)] += self.total_angle
        psi[~ring] = psi[ring].mean()  # the apex takes the angle of its face's other corners
        return c

    def _source_coords(self, pts) -> np.ndarray:
        if pts.is_vertex[0]:
            return self._coords[pts.vertex[0]]
        polar = self._face_polar(int(pts.face[0]))
        # Barycentric interpolation is linear in the unrolled plane, so interpolate Cartesian
        # coordinates in a frame turned to the face's mean angle (no wrap at ±π).
        ref = polar[:, 1].mean()
        local = np.stack([polar[:, 0] * np.cos(polar[:, 1] - ref), polar[:, 0] * np.sin(polar[:, 1] - ref)], 1)
        x, y = pts.bary[0] @ local
        return np.array([np.hypot(x, y), (ref + np.arctan2(y, x)) % self.total_angle])


def _cone_oracle(mesh: "_ConeMesh", p: np.ndarray) -> np.ndarray:
    r, psi = mesh._coords[:, 0], mesh._coords[:, 1]
    phi = np.abs(psi - p[1]) % mesh.total_angle
    phi = np.minimum(phi, mesh.total_angle - phi)  # < pi because the total angle is < 2 pi
    return np.sqrt(np.maximum(r**2 + p[0] ** 2 - 2 * r * p[0] * np.cos(phi), 0.0))


def cone(n_around: int = 32, n_rings: int = 8, *, radius: float = 1.0, height: float = 1.0) -> ExampleMesh:
    """A pyramid on a regular ``n_around``-gon with its apex, open at the base (one boundary loop).

    Developable away from the apex: unrolled about the apex it is a planar fan of total angle
    Φ < 2π, so the exact distance between slant radii r1, r2 and unrolled angle gap φ (the
    shorter way round, always < π) is √(r1² + r2² − 2 r1 r2 cos φ).
    """
    n, m = _check_count(n_around, 3, "n_around"), _check_count(n_rings, 1, "n_rings")
    theta = 2 * np.pi * np.arange(n) / n
    s = np.arange(1, m + 1) / m  # ring j at fraction s of the way from apex to base
    S, T = np.meshgrid(s, theta, indexing="ij")
    ring = np.stack([radius * S * np.cos(T), radius * S * np.sin(T), height * (1 - S)], -1).reshape(-1, 3)
    vertices = np.vstack([[0.0, 0.0, height], ring])
    slant = np.hypot(radius, height)
    alpha = 2 * np.arcsin(np.sin(np.pi / n) * radius / slant)  # apex angle of each side face
    K = np.tile(np.arange(n), m)
    coords = np.vstack([[0.0, 0.0], np.stack([np.repeat(s, n) * slant, K * alpha], 1)])
    apex_faces = np.stack([np.zeros(n, int), 1 + (np.arange(n) + 1) % n, 1 + np.arange(n)], 1)
    faces = np.vstack([apex_faces, 1 + _grid_faces(n, m, wrap_x=True)]) if m > 1 else apex_faces
    mesh = _ConeMesh.__new__(_ConeMesh)
    mesh.total_angle = n * alpha
    ExampleMesh.__init__(mesh, vertices, faces, name="cone", coords=coords, oracle=_cone_oracle)
    return mesh


# ---------------------------------------------------------------------- sphere and torus
def _icosahedron() -> tuple[np.ndarray, np.ndarray]:
    t = (1 + 5**0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                  [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], float)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
                  [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
                  [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    return v / np.linalg.norm(v, axis=1, keepdims=True), f


def _subdivide(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Loop-style 1-to-4 split with new vertices at edge midpoints pushed to the unit sphere."""
    pairs = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    edges, inverse = np.unique(pairs, axis=0, return_inverse=True)
    mid = v[edges].mean(axis=1)
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    m = len(f)
    e01, e12, e20 = (len(v) + inverse.reshape(-1)[k * m : (k + 1) * m] for k in range(3))
    a, b, c = f[:, 0], f[:, 1], f[:, 2]
    faces = np.concatenate([np.stack(x, 1) for x in ([a, e01, e20], [b, e12, e01], [c, e20, e12], [e01, e12, e20])])
    return np.vstack([v, mid]), faces


def _great_circle_oracle(mesh: ExampleMesh, p: np.ndarray) -> np.ndarray:
    r = mesh.radius
    cos = np.clip(mesh.vertices @ p / (r * np.linalg.norm(p)), -1.0, 1.0)
    return r * np.arccos(cos)


def icosphere(subdivisions: int = 3, *, radius: float = 1.0) -> ExampleMesh:
    """Subdivided icosahedron on the sphere of ``radius``: 20·4^k faces, closed, genus 0.

    ``analytic_distance`` is the great-circle distance R·arccos(x·y/R²), the limit of the
    polyhedral geodesic distance under refinement (``analytic_is_exact`` is False).
    """
    k = _check_count(subdivisions, 0, "subdivisions")
    v, f = _icosahedron()
    for _ in range(k):
        v, f = _subdivide(v, f)
    mesh = ExampleMesh.__new__(ExampleMesh)
    mesh.radius = float(radius)
    ExampleMesh.__init__(mesh, v * radius, f, name="icosphere", oracle=_great_circle_oracle, exact=False)
    return mesh


def torus(n_major: int = 32, n_minor: int = 16, *, major_radius: float = 1.0, minor_radius: float = 0.3) -> ExampleMesh:
    """A closed torus of genus 1 on an ``n_major × n_minor`` grid (no analytic distance)."""
    n, m = _check_count(n_major, 3, "n_major"), _check_count(n_minor, 3, "n_minor")
    u, w = np.meshgrid(2 * np.pi * np.arange(n) / n, 2 * np.pi * np.arange(m) / m, indexing="xy")
    rr = major_radius + minor_radius * np.cos(w)
    vertices = np.stack([rr * np.cos(u), rr * np.sin(u), minor_radius * np.sin(w)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="xy")
    i, j = i.ravel(), j.ravel()
    a, b = j * n + i, j * n + (i + 1) % n
    c, d = ((j + 1) % m) * n + (i + 1) % n, ((j + 1) % m) * n + i
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return ExampleMesh(vertices, faces, name="torus")


def tetrahedron() -> ExampleMesh:
    """The regular tetrahedron with unit edges (4 V, 6 E, 4 F, closed)."""
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float) / (2 * 2**0.5)
    f = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    return ExampleMesh(v, f, name="tetrahedron")
