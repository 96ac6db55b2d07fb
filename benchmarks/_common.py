"""Shared benchmark helpers: locating the shared meshes, timing with medians, machine info."""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Callable

SHARED = Path(os.environ.get("GEODESIA_SHARED", Path(__file__).resolve().parents[2] / "shared"))
MESHES = SHARED / "meshes"


def timed(fn: Callable[[], object], repeat: int = 7) -> tuple[float, float, object]:
    """(median, min) seconds over ``repeat`` runs, and the last result."""
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), result


def timed_pair(ours: Callable[[], object], theirs: Callable[[], object], repeat: int = 7):
    """Median seconds of two functions run alternately (so drifting load hits both alike)."""
    a, b, ra, rb = [], [], None, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        ra = ours()
        a.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        rb = theirs()
        b.append(time.perf_counter() - t0)
    return statistics.median(a), statistics.median(b), ra, rb


def timed_round_robin(fns: list[Callable[[], object]], repeat: int = 7) -> list[float]:
    """Median seconds of each function, run in turn ``repeat`` times (a ratio of two of them
    then sees the machine in the same state: this machine's speed drifts 2x within minutes)."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for fn, t in zip(fns, times):
            t0 = time.perf_counter()
            fn()
            t.append(time.perf_counter() - t0)
    return [statistics.median(t) for t in times]


def clock(fn: Callable[[], object]) -> tuple[float, object]:
    """(seconds, result) of one call."""
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def load_quietly(path):
    """A shared mesh, without the warnings its known defects raise (they are tested elsewhere)."""
    import warnings

    import geodesia as gd

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        return gd.load(path)


def peers_accept(mesh) -> bool:
    """What potpourri3d/geometry-central take: manifold, oriented, no unreferenced vertices."""
    return mesh.is_manifold and mesh.is_consistently_oriented and not len(mesh.unreferenced_vertices)


def machine() -> str:
    import numpy
    import scipy

    import geodesia

    return (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {sys.version.split()[0]}, "
            f"geodesia {geodesia.__version__}, numpy {numpy.__version__}, scipy {scipy.__version__}")


def mesh_paths(names: list[str] | None) -> list[Path]:
    if names:
        return [Path(n) if Path(n).exists() else MESHES / n for n in names]
    return sorted(p for p in MESHES.glob("*") if p.suffix in (".obj", ".off", ".ply"))


def default_source(mesh) -> int:
    """PEERS.md's rule: the lowest-index vertex of the largest connected component."""
    import numpy as np

    labels = np.asarray(mesh.vertex_components)
    largest = int(np.argmax(np.bincount(labels[labels >= 0])))
    return int(np.flatnonzero(labels == largest)[0])
