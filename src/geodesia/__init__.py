"""geodesia: geodesic distances and paths on triangle meshes and grids."""

from importlib.metadata import PackageNotFoundError, version as _version

from . import apps, examples, grid, linalg, operators, viz
from .apps import (LandmarkIndex, cut_locus, eccentricity, eccentricity_histogram, farthest_point_sampling, geodesic_remesh,
                   fuzzy_geodesic, fuzzy_intersection, geodesic_kernel, histogram_distance, retrieve, voronoi)
from .distance import (ExactSolver, FastMarchingSolver, GraphSolver, HeatSolver, RegularizedSolver,
                       VirtualSourceSolver, distance)
from .errors import GeodesiaError, GeodesiaWarning, InputError, MeshError, SolverError
from .io import load, save, save_field
from .mesh import TriangleMesh, VertexType
from .paths import (FlipGeodesicSolver, backtrace_path, correct_path, edge_path_along, exp_map, flip_geodesic, geodesic_path,
                    trace_geodesic, trace_geodesics)
from .points import SurfacePoint, SurfacePoints
from .scale import pairwise_distances
from .scale_dask import batch_distances
from .results import Path, PropagationResult, ShortenedPath, TraceResult

try:
    __version__ = _version("geodesia")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__all__ = [
    "TriangleMesh", "VertexType", "SurfacePoint", "SurfacePoints", "Path", "PropagationResult",
    "distance", "pairwise_distances", "batch_distances", "LandmarkIndex", "voronoi", "farthest_point_sampling", "eccentricity",
    "eccentricity_histogram", "histogram_distance", "retrieve", "fuzzy_geodesic", "fuzzy_intersection",
    "geodesic_kernel", "cut_locus", "geodesic_remesh", "GraphSolver", "ExactSolver", "HeatSolver", "FastMarchingSolver", "VirtualSourceSolver", "RegularizedSolver", "operators", "linalg", "grid", "viz", "geodesic_path", "backtrace_path", "FlipGeodesicSolver", "flip_geodesic", "edge_path_along", "ShortenedPath", "correct_path", "trace_geodesic", "trace_geodesics", "exp_map", "TraceResult", "load", "save", "save_field", "examples",
    "GeodesiaError", "MeshError", "InputError", "SolverError", "GeodesiaWarning",
]
