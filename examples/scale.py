"""Distance matrices: dense, sparse within a radius, and resumable in a Zarr store, with a
picture of the dense one.

    python examples/scale.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import geodesia as gd

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
out.mkdir(parents=True, exist_ok=True)
mesh = gd.examples.icosphere(3)
D = gd.pairwise_distances(mesh, method="exact")
print(f"dense all pairs {D.shape}, symmetric to {np.abs(D - D.T).max():.1e}")
S = gd.pairwise_distances(mesh, method="fast_marching", max_distance=0.3)
print(f"sparse within 0.3: {S.nnz} entries ({S.nnz / D.size:.1%} of the matrix)")
try:
    z = gd.pairwise_distances(mesh, method="heat", out=str(out / "D.zarr"), chunk=128)
    print(f"Zarr store {out / 'D.zarr'}: {z.shape}, chunks done {len(z.attrs['done'])}")
except gd.InputError as exc:  # zarr not installed
    print(f"skipped the Zarr store: {exc}")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("no picture: matplotlib is not installed")
else:
    order = np.argsort(mesh.vertices[:, 2])  # rows and columns by height: the band structure shows
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.2))
    im = axes[0].imshow(D[np.ix_(order, order)], cmap="magma")
    axes[0].set_title("exact all-pairs distances (by height)")
    fig.colorbar(im, ax=axes[0], shrink=0.8)
    axes[1].spy(S[np.ix_(order, order)], markersize=0.3)
    axes[1].set_title("sparse: within 0.3 (fast marching)")
    fig.tight_layout()
    fig.savefig(out / "scale.png", dpi=80)
    print(f"picture: {out / 'scale.png'}")
