"""Exceptions and warnings raised by geodesia."""

from __future__ import annotations

__all__ = ["GeodesiaError", "MeshError", "InputError", "SolverError", "GeodesiaWarning"]


class GeodesiaError(Exception):
    """Base class of every geodesia exception."""


class InputError(GeodesiaError, ValueError):
    """An argument (sources, targets, options) is invalid; the message names it."""


class MeshError(InputError):
    """The mesh is unusable (or unusable for the method asked); the message names the element."""


class SolverError(GeodesiaError, RuntimeError):
    """A numerical method failed on valid input."""


class GeodesiaWarning(UserWarning):
    """Degraded but valid input or output (zero-area faces, unreached vertices, ...)."""
