"""Distance matrices: dense, sparse within a radius, and resumable in a Zarr store.

    python examples/scale.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import geodesia as gd

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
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
