"""Every real mesh in ../shared/meshes loads with the counts of its SOURCES.md; skips when absent."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import geodesia as gd
from conftest import shared_mesh_path

# name: V, F, components, boundary loops, boundary edges, non-manifold edges, non-manifold vertices,
# inconsistent edges, unreferenced vertices, genus (None: not manifold)
TABLE = {
    "spot.obj": (2930, 5856, 1, 0, 0, 0, 0, 0, 0, 0),
    "truck.obj": (2956, 4770, 50, 144, 1388, 54, 119, 64, 0, None),
    "fertility.off": (4494, 9000, 1, 0, 0, 0, 0, 0, 0, 4),
    "fandisk.obj": (6475, 12946, 1, 0, 0, 0, 0, 0, 0, 0),
    "face.obj": (25905, 51712, 1, 1, 96, 0, 0, 0, 0, 0),
    "stanford-bunny.obj": (35947, 69451, 1, 5, 223, 0, 0, 0, 1113, 0),
    "armadillo.obj": (43243, 86482, 1, 0, 0, 0, 0, 0, 0, 0),
    "nefertiti.obj": (49971, 99938, 1, 0, 0, 0, 0, 0, 0, 0),
    "ogre.obj": (62194, 124008, 44, 12, 236, 0, 3, 0, 0, None),
    "macaque_147k.ply": (147460, 294912, 2, 0, 0, 0, 0, 0, 0, 0),
}


@pytest.mark.parametrize("name", sorted(TABLE))
def test_counts_match_sources(name):
    path = shared_mesh_path(name)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        m = gd.load(path)
    expected = TABLE[name]
    got = (
        m.n_vertices, m.n_faces, m.n_components, len(m.boundary_loops), len(m.boundary_edges),
        len(m.nonmanifold_edges), len(m.nonmanifold_vertices), len(m.inconsistent_edges),
        len(m.unreferenced_vertices), m.genus,
    )
    assert got == expected
    if name == "ogre.obj":  # four zero-area faces: reported with a warning, not refused
        assert len(m.degenerate_faces) == 4
        assert any(issubclass(w.category, gd.GeodesiaWarning) for w in caught)
    # Graph distances run everywhere and agree with scipy.
    from scipy.sparse.csgraph import dijkstra

    src = int(np.flatnonzero(m.vertex_components == 0)[0])
    d = gd.distance(m, src)
    np.testing.assert_allclose(d, dijkstra(m.adjacency_matrix, indices=src), rtol=1e-12)
    assert np.all(np.isinf(d[m.unreferenced_vertices]))
