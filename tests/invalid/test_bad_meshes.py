"""Every class of bad mesh input raises MeshError (a ValueError) naming the problem; fuzzing the
constructor lets nothing but ValueError/TypeError escape."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import geodesia as gd

V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
F = [[0, 1, 2], [1, 3, 2]]

BAD = [
    ("vertices shape", np.zeros((4, 4)), F, r"vertices must have shape \(n, 3\)"),
    ("vertices 1-D", np.zeros(12), F, "vertices must have shape"),
    ("vertices dtype", np.array([["a", "b", "c"]] * 4), F, "vertices must be real numbers"),
    ("complex", np.zeros((4, 3), complex), F, "vertices must be real numbers"),
    ("ragged", [[0, 0, 0], [1, 0]], F, "vertices"),
    ("empty vertices", np.zeros((0, 3)), F, "empty"),
    ("NaN", [[0, 0, 0], [1, 0, np.nan], [0, 1, 0], [1, 1, 0]], F, r"vertices\[1, 2\]=nan is not finite"),
    ("inf", [[0, 0, 0], [1, 0, 0], [0, np.inf, 0], [1, 1, 0]], F, r"vertices\[2, 1\]=inf"),
    ("huge", [[0, 0, 0], [1e200, 0, 0], [0, 1, 0], [1, 1, 0]], F, r"vertices\[1, 0\]=1e\+200 is too large"),
    ("faces shape", V, [[0, 1, 2, 3]], r"faces must have shape \(m, 3\)"),
    ("empty faces", V, np.zeros((0, 3), int), "empty"),
    ("float faces", V, np.array(F, float), "integer vertex indices"),
    ("bool faces", V, np.ones((2, 3), bool), "integer vertex indices"),
    ("index too large", V, [[0, 1, 2], [1, 4, 2]], r"faces\[1, 1\]=4 is out of range for a mesh with 4 vertices"),
    ("negative index", V, [[0, -1, 2]], r"faces\[0, 1\]=-1 is out of range"),
    ("huge uint64", V, np.array([[0, 1, 2**63 + 5]], np.uint64), "out of range"),
    ("repeated vertex", V, [[0, 1, 2], [1, 1, 3]], r"face 1 repeats a vertex"),
    ("duplicate faces", V, [[0, 1, 2], [1, 3, 2], [2, 0, 1]], r"faces 0 and 2 are duplicates"),
]


@pytest.mark.parametrize("label, vertices, faces, message", BAD, ids=[b[0] for b in BAD])
def test_bad_mesh_raises_mesh_error(label, vertices, faces, message):
    with pytest.raises(gd.MeshError, match=message) as info:
        gd.TriangleMesh(vertices, faces)
    assert isinstance(info.value, ValueError)


def test_core_rejects_bad_faces_directly():
    """The C++ backstop raises ValueError even when the Python checks are bypassed."""
    from geodesia import _core

    with pytest.raises(ValueError, match="out of range"):
        _core.MeshConnectivity(np.array([[0, 1, 9]], np.int64), 3)
    with pytest.raises(ValueError, match="repeats a vertex"):
        _core.MeshConnectivity(np.array([[0, 1, 1]], np.int64), 3)
    with pytest.raises(ValueError):
        _core.MeshConnectivity(np.array([[0, 1, 2]], np.int64), -1)
    with pytest.raises(ValueError, match="shape"):
        _core.MeshConnectivity(np.array([[0, 1, 2, 3]], np.int64), 4)
    with pytest.raises(TypeError):
        _core.MeshConnectivity(np.array([["a", "b", "c"]]), 3)  # no conversion: nanobind refuses


@settings(max_examples=300, deadline=None)
@given(
    n=st.integers(1, 8),
    faces=hnp.arrays(np.int64, st.tuples(st.integers(0, 10), st.integers(0, 4)), elements=st.integers(-3, 10)),
    scale=st.sampled_from([1.0, 1e-300, 1e300, np.nan]),
)
def test_fuzz_constructor(n, faces, scale):
    rng = np.random.default_rng(n)
    vertices = rng.normal(size=(n, 3)) * scale
    try:
        m = gd.TriangleMesh(vertices, faces)
    except (ValueError, TypeError):
        return
    except gd.GeodesiaWarning:
        return
    assert m.n_faces == len(faces)
    gd.distance(m, 0)  # whatever survived validation must be usable
