"""Every distance method on a sphere against the great-circle distance, the exact solver's
approximate mode, and a picture of the exact field with isolines.

    python examples/distances.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import geodesia as gd
from geodesia.distance import SOLVERS

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
out.mkdir(parents=True, exist_ok=True)
sphere = gd.examples.icosphere(4)
exact = sphere.analytic_distance(0)
for method in sorted(SOLVERS):
    d = gd.distance(sphere, 0, method=method)
    print(f"{method:15s} mean error {np.mean(np.abs(d - exact)) / np.pi:.2%} of the half circumference")

torus = gd.examples.torus(96, 48)
d_star = gd.ExactSolver(torus).distance(0)
for eps in (1e-2, 1e-3):
    approx = gd.ExactSolver(torus, epsilon=eps)
    d = approx.distance(0)
    ok = d_star > 0
    print(f"exact, epsilon={eps:g}: max relative error {np.max(np.abs(d[ok] - d_star[ok]) / d_star[ok]):.1e}, "
          f"{approx.last_merges} window merges")
try:
    picture = gd.viz.render_png(torus, d_star, out / "distances.png", levels=16, size=(640, 480))
    print(f"picture: {picture}")
except gd.InputError as exc:  # matplotlib not installed
    print(f"no picture: {exc}")
