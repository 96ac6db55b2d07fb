"""Geodesic paths on a cylinder (developable: the unrolled straight line is exact) by every path
method, FlipOut loops on a torus, a straightest geodesic, and a picture of paths on the torus.

    python examples/paths.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import geodesia as gd

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
out.mkdir(parents=True, exist_ok=True)

cylinder = gd.examples.cylinder(48, 17)
a, b = 1, cylinder.n_vertices - 30
exact = cylinder.analytic_distance(a)[b]
for method in sorted(gd.paths.PATH_METHODS):
    p = gd.geodesic_path(cylinder, a, b, method=method)
    print(f"{method:15s} length {p.length:.6f}  (exact {exact:.6f}, {len(p.points)} points)")

torus = gd.examples.torus(64, 32)
top = [8 * 64 + i for i in range(64)]  # the top circle slides to the inner equator
loop = gd.FlipGeodesicSolver(torus).loop(top)
print(f"torus loop: length {loop.length:.5f}, inner equator polygon {64 * 2 * 0.7 * np.sin(np.pi / 64):.5f}")

t = gd.trace_geodesic(gd.examples.icosphere(4), 0, [0.0, 1.0, 0.0], np.pi)
print(f"half great circle traced: ends at {np.round(t.path.points[-1], 4)} (antipode of vertex 0)")

flip = gd.FlipGeodesicSolver(torus)
paths = [loop, flip.path(0, 1500, start="exact"), flip.path(40, 1900, start="exact")]
try:
    field = gd.ExactSolver(torus).distance(0)
    picture = gd.viz.render_png(torus, field, out / "paths.png", paths=paths, levels=10, size=(640, 480))
    print(f"picture: {picture}")
except gd.InputError as exc:  # matplotlib not installed
    print(f"no picture: {exc}")
