"""Geodesic Delaunay remeshing of a torus, uniform and curvature-adapted, written as PLY files,
and a picture of the distance to the nearest sample of the adapted one (its geodesic Voronoi
cells are the basins).

    python examples/remesh.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import geodesia as gd

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
out.mkdir(parents=True, exist_ok=True)
torus = gd.examples.torus(96, 48)
for density in (None, "curvature"):
    r = gd.geodesic_remesh(torus, 600, density=density)
    path = out / f"torus_{density or 'uniform'}.ply"
    gd.save(path, r.mesh)
    angles = np.degrees(r.mesh.corner_angles.min(axis=1)).mean()
    print(f"{density or 'uniform':10s}: {r.mesh.n_vertices} vertices, genus {r.mesh.genus}, "
          f"mean smallest angle {angles:.1f} deg -> {path}")

to_samples = gd.distance(torus, [int(s) for s in r.samples], method="fast_marching")
try:
    picture = gd.viz.render_png(torus, to_samples, out / "applications.png", levels=4, cmap="magma",
                                size=(640, 480))
    print(f"picture: {picture}")
except gd.InputError as exc:  # matplotlib not installed
    print(f"no picture: {exc}")
