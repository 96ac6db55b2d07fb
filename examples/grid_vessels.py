"""A minimal path along a bright curve in a synthetic image (grid Fast Marching with an
intensity potential), and anisotropic meshing of a square.

    python examples/grid_vessels.py
"""

import numpy as np

import geodesia as gd

n = 128
y, x = np.mgrid[0:n, 0:n]
centre = 64 + 30 * np.sin(x / n * 2 * np.pi)           # a bright sinusoidal vessel
image = np.exp(-((y - centre) ** 2) / 20.0)
W = gd.grid.metrics.intensity_potential(image, value=1.0)
start, end = (centre[0, 2], 2.0), (centre[0, n - 3], n - 3.0)
U = gd.grid.distance([start], (n, n), cost=W)
path = gd.grid.geodesic_path(U, end)
off = np.abs(path[:, 0] - (64 + 30 * np.sin(path[:, 1] / n * 2 * np.pi)))
print(f"path of {len(path)} points stays within {off.max():.2f} px of the vessel centreline")

mesh = gd.grid.geodesic_mesh((81, 81), 60, spacing=1 / 80, metric=np.diag([1.0, 9.0])).mesh
e = mesh.vertices[mesh.edges[:, 1]] - mesh.vertices[mesh.edges[:, 0]]
print(f"anisotropic mesh: {mesh.n_vertices} vertices, edges {np.abs(e[:, 0]).mean() / np.abs(e[:, 1]).mean():.1f}x "
      "longer in x than in y")
