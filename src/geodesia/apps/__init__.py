"""Applications built on distances: landmarks (A* lower bounds), and later Voronoi, sampling, ..."""

from .landmarks import LandmarkIndex

__all__ = ["LandmarkIndex"]
