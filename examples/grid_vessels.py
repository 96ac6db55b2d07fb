"""A minimal path along a bright curve in a synthetic image (grid Fast Marching with an
intensity potential), a Riemannian (3D anisotropic) distance, anisotropic meshing of a square,
and a picture of the first.

    python examples/grid_vessels.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import geodesia as gd

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
out.mkdir(parents=True, exist_ok=True)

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

H = np.array([[4.0, 1.0, 0.0], [1.0, 2.0, 0.5], [0.0, 0.5, 1.0]])  # a constant 3D metric
V = gd.grid.distance([(20.0, 20.0, 20.0)], (41, 41, 41), metric=H)
X = np.stack(np.mgrid[0:41, 0:41, 0:41], -1) - 20.0
truth = np.sqrt(np.einsum("...i,ij,...j->...", X, H, X))
print(f"3D Riemannian distance: mean error {np.abs(V - truth).mean() / truth.max():.2%} of the largest")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("no picture: matplotlib is not installed")
else:
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.2))
    axes[0].imshow(image, cmap="gray")
    axes[0].plot(path[:, 1], path[:, 0], "r-", lw=2)
    axes[0].set_title("image and minimal path")
    im = axes[1].imshow(U, cmap="viridis")
    axes[1].contour(U, 15, colors="k", linewidths=0.5)
    axes[1].plot(path[:, 1], path[:, 0], "r-", lw=2)
    axes[1].set_title("travel time U (cost 1/(eps + |f - 1|))")
    fig.colorbar(im, ax=axes[1], shrink=0.8)
    for ax in axes:
        ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(out / "grids.png", dpi=80)
    print(f"picture: {out / 'grids.png'}")
