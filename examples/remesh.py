"""Geodesic Delaunay remeshing of a torus, uniform and curvature-adapted, written as PLY files.

    python examples/remesh.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import geodesia as gd

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
torus = gd.examples.torus(96, 48)
for density in (None, "curvature"):
    r = gd.geodesic_remesh(torus, 600, density=density)
    path = out / f"torus_{density or 'uniform'}.ply"
    gd.save(path, r.mesh)
    angles = np.degrees(r.mesh.corner_angles.min(axis=1)).mean()
    print(f"{density or 'uniform':10s}: {r.mesh.n_vertices} vertices, genus {r.mesh.genus}, "
          f"mean smallest angle {angles:.1f} deg -> {path}")
