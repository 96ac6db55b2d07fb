"""Shared fixtures: meshes grouped like geometry-central's asset suite, and the real test meshes."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import geodesia as gd

# ../shared next to the checkout holds real meshes; tests that need them skip when it is absent.
SHARED = Path(os.environ.get("GEODESIA_SHARED", Path(__file__).resolve().parents[2] / "shared"))
MESHES = SHARED / "meshes"


def shared_mesh_path(name: str) -> Path:
    path = MESHES / name
    if not path.is_file():
        pytest.skip(f"{path} not available")
    return path


def load_shared(name: str) -> gd.TriangleMesh:
    """A shared mesh without the warnings its known defects raise (skips when absent)."""
    import warnings

    path = shared_mesh_path(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        return gd.load(path)


def largest_component_source(mesh: gd.TriangleMesh) -> int:
    """PEERS.md's source: the lowest vertex of the largest connected component."""
    comp = np.asarray(mesh.vertex_components)
    return int(np.flatnonzero(comp == np.argmax(np.bincount(comp[comp >= 0])))[0])


def two_triangles_bowtie() -> gd.TriangleMesh:
    """Two triangles sharing only vertex 0: a non-manifold vertex."""
    v = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]]
    return gd.TriangleMesh(v, [[0, 1, 2], [0, 3, 4]])


def fin() -> gd.TriangleMesh:
    """Three triangles on edge (0, 1): a non-manifold edge."""
    v = [[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1]]
    return gd.TriangleMesh(v, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])


def two_components() -> gd.TriangleMesh:
    a = gd.examples.tetrahedron()
    v = np.vstack([a.vertices, a.vertices + [3, 0, 0]])
    f = np.vstack([a.faces, a.faces + 4])
    return gd.TriangleMesh(v, f)


@pytest.fixture(params=["plane_grid", "jittered_plane", "cylinder", "cone", "icosphere", "torus", "plane_with_hole"])
def example_mesh(request) -> gd.TriangleMesh:
    return {
        "plane_grid": lambda: gd.examples.plane_grid(9, 7),
        "jittered_plane": lambda: gd.examples.plane_grid(9, 9, jitter=0.4, seed=3),
        "cylinder": lambda: gd.examples.cylinder(12, 5),
        "cone": lambda: gd.examples.cone(12, 4),
        "icosphere": lambda: gd.examples.icosphere(2),
        "torus": lambda: gd.examples.torus(12, 8),
        "plane_with_hole": lambda: gd.examples.plane_with_hole(11),
    }[request.param]()


# The robustness matrix (tests/test_robustness_matrix.py) fills this: (method, mesh) -> outcome.
ROBUSTNESS: dict = {}


def pytest_terminal_summary(terminalreporter):
    """Print the robustness matrix (method x mesh: ok / named error / time) when it ran."""
    if not ROBUSTNESS:
        return
    methods = sorted({m for m, _ in ROBUSTNESS})
    meshes = sorted({n for _, n in ROBUSTNESS})
    terminalreporter.write_sep("-", "robustness matrix (vertex and face-point sources)")
    terminalreporter.write_line("| method | " + " | ".join(meshes) + " |")
    terminalreporter.write_line("|---" * (len(meshes) + 1) + "|")
    for m in methods:
        cells = [ROBUSTNESS.get((m, n), "-") for n in meshes]
        terminalreporter.write_line(f"| {m} | " + " | ".join(cells) + " |")
