"""Geodesics on regular grids and images: Fast Marching with a cost W(x), paths, image metrics,
meshing of planar domains under a metric."""

from . import metrics
from .marching import GridResult, distance, propagate
from .meshing import geodesic_mesh
from .paths import geodesic_path
from .shapes import ShapeEccentricity, shape_distance, shape_eccentricity

__all__ = ["distance", "propagate", "GridResult", "geodesic_path", "metrics", "shape_distance",
           "shape_eccentricity", "ShapeEccentricity", "geodesic_mesh"]
