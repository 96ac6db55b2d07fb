"""Applications built on distances: Voronoi diagrams, sampling, eccentricity and retrieval,
fuzzy geodesics, cut loci, geodesic kernels, landmarks for A* queries, geodesic remeshing."""

from .cut_locus import cut_locus, cut_locus_edges
from .fuzzy import fuzzy_geodesic, fuzzy_intersection
from .kernels import geodesic_kernel, smallest_eigenvalue
from .landmarks import LandmarkIndex
from .remesh import RemeshResult, geodesic_remesh
from .sampling import SamplingResult, farthest_point_sampling
from .shape import Eccentricity, eccentricity, eccentricity_histogram, histogram_distance, retrieve
from .voronoi import VoronoiDiagram, voronoi

__all__ = [
    "LandmarkIndex", "voronoi", "VoronoiDiagram", "farthest_point_sampling", "SamplingResult", "eccentricity",
    "Eccentricity", "eccentricity_histogram", "histogram_distance", "retrieve", "fuzzy_geodesic",
    "fuzzy_intersection", "geodesic_kernel", "smallest_eigenvalue", "cut_locus", "cut_locus_edges",
    "geodesic_remesh", "RemeshResult",
]
