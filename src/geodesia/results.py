"""Structured results: frozen dataclasses with read-only arrays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .points import SurfacePoints

__all__ = ["Path", "ShortenedPath", "PropagationResult", "TraceResult"]


@dataclass(frozen=True, eq=False)
class Path:
    """A polyline on the surface.

    Attributes
    ----------
    points : (k, 3) positions of the polyline's vertices.
    surface_points : the same points as (face, barycentric) pairs.
    length : sum of the segment lengths.
    closed : whether the last point joins the first.
    """

    points: np.ndarray
    surface_points: SurfacePoints
    length: float
    closed: bool = False

    def __len__(self) -> int:
        return len(self.points)

    @classmethod
    def _trusted(cls, points: np.ndarray, surface_points: SurfacePoints, length: float) -> "Path":
        """An open path from the core's output, without the dataclass machinery (a hot path)."""
        self = object.__new__(cls)
        for name, value in (("points", points), ("surface_points", surface_points), ("length", length),
                            ("closed", False)):
            object.__setattr__(self, name, value)
        return self

    @classmethod
    def on_surface(cls, mesh, surface_points: SurfacePoints, *, closed: bool = False) -> "Path":
        """The open polyline through ``surface_points`` of ``mesh``, its length measured in 3D."""
        points = np.einsum("kc,kcd->kd", surface_points.barycentric, mesh.vertices[mesh.faces[surface_points.faces]])
        points.flags.writeable = False
        length = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
        return cls(points=points, surface_points=surface_points, length=length, closed=closed)


@dataclass(frozen=True, eq=False)
class ShortenedPath(Path):
    """A `Path` made locally shortest by an iterative method (FlipOut, path correction).

    Attributes
    ----------
    vertices : mesh vertices the curve passes through, in order (FlipOut: its intrinsic edge
        path's vertices, endpoints included; correction: the vertices it still touches).
    max_bend : the largest remaining π − (smaller angle) at a free joint, in radians; 0 when
        the curve is straight everywhere it is allowed to move.
    iterations : wedges straightened (FlipOut) or correction passes.
    """

    vertices: np.ndarray = None
    max_bend: float = 0.0
    iterations: int = 0


@dataclass(frozen=True, eq=False)
class PropagationResult:
    """Everything a front propagation knows about each vertex.

    Attributes
    ----------
    distance : (n,) float64, inf where not reached.
    nearest_source : (n,) int64 index (into the sources given) of the closest source; -1 if not reached.
    predecessor : (n,) int64 previous vertex on the shortest path; -1 at seeds and unreached vertices.
    """

    distance: np.ndarray
    nearest_source: np.ndarray
    predecessor: np.ndarray


@dataclass(frozen=True, eq=False)
class TraceResult:
    """A straightest geodesic: ``path`` (a `Path` through every crossing), ``end_point`` (a
    `SurfacePoint`), ``end_direction`` (unit 3D tangent at the end), ``length`` travelled (less
    than asked when it ``hit_boundary``)."""

    path: Path
    end_point: object
    end_direction: np.ndarray
    length: float
    hit_boundary: bool
