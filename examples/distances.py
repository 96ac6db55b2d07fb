"""Every distance method on a sphere against the great-circle distance.

    python examples/distances.py
"""

import numpy as np

import geodesia as gd

sphere = gd.examples.icosphere(4)
exact = sphere.analytic_distance(0)
from geodesia.distance import SOLVERS

for method in sorted(SOLVERS):
    d = gd.distance(sphere, 0, method=method)
    print(f"{method:15s} mean error {np.mean(np.abs(d - exact)) / np.pi:.2%} of the half circumference")
