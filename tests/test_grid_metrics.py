"""Metrics from images: structure tensors, eigenvalue mapping, anisotropy (Peyré & Cohen eqs. 2,
8, 9), and structure-following paths in 2D textures and 3D volumes."""

import numpy as np
import pytest

import geodesia as gd
from geodesia.grid import metrics


def test_structure_tensor_of_a_ramp_points_along_its_level_lines():
    i, j = np.mgrid[0:60, 0:60].astype(float)
    T = metrics.structure_tensor(0.5 * j, sigma=2.0)  # f grows along axis 1: level lines run along axis 0
    # Away from the borders (Gaussian supports of 4σ reach them), (∇f)⊥(∇f)⊥ᵀ up to the truncated
    # Gaussian derivative's slope (scipy's kernel: 1 − 7e-5 on a ramp).
    np.testing.assert_allclose(T[20:40, 20:40], np.broadcast_to([[0.25, 0.0], [0.0, 0.0]], (20, 20, 2, 2)),
                               rtol=1e-3, atol=1e-9)
    H = metrics.tensor_metric(T, eps=1e-2)
    np.testing.assert_allclose(H[30, 30], np.diag([1 / 0.26, 1 / 0.01]), rtol=1e-3)
    k = np.arange(40.0)  # 3D: the level planes of f = x2 hold axes 0 and 1
    T3 = metrics.structure_tensor(np.broadcast_to(k, (30, 30, 40)).copy(), sigma=1.0)
    np.testing.assert_allclose(T3[15, 15, 20], np.diag([1.0, 1.0, 0.0]), rtol=1e-3, atol=1e-9)


def test_anisotropy_and_its_reset():
    assert metrics.anisotropy(np.diag([3.0, 1.0])) == pytest.approx(0.5)
    R = np.array([[np.cos(0.4), -np.sin(0.4)], [np.sin(0.4), np.cos(0.4)]])
    H = R @ np.diag([9.0, 1.0]) @ R.T
    H2 = metrics.with_anisotropy(H, 0.3)
    assert metrics.anisotropy(H2) == pytest.approx(0.3)
    w, v = np.linalg.eigh(H2)
    assert abs(abs(v[:, 1] @ R[:, 0]) - 1) < 1e-12  # the same dominant direction
    np.testing.assert_allclose(metrics.with_anisotropy(H, 0.0), np.eye(2), atol=1e-12)
    H3 = metrics.with_anisotropy(np.diag([1.0, 2.0, 5.0]), 0.6, normalize=False)
    np.testing.assert_allclose(np.linalg.eigvalsh(H3), [1.2, 2.1, 4.8])  # m = 3; 2 sits at 1/4 of the span
    with pytest.raises(gd.InputError, match="alpha"):
        metrics.with_anisotropy(H, 1.0)
    with pytest.raises(gd.InputError, match="positive"):
        metrics.tensor_metric(np.eye(2), psi=lambda mu: -mu)
    with pytest.raises(gd.InputError, match="symmetric"):
        metrics.anisotropy([[1.0, 2.0], [0.0, 1.0]])


def test_geodesics_follow_a_ring_texture():
    n, c = 161, 80.0
    i, j = np.mgrid[0:n, 0:n].astype(float)
    r = np.hypot(i - c, j - c)
    texture = np.sin(r / 1.5)  # concentric rings
    H = metrics.tensor_metric(metrics.structure_tensor(texture, sigma=2.0), eps=0.05)
    assert 0.5 < np.median(metrics.anisotropy(H)[r > 10]) < 1
    seed = (c, c + 30)  # on the ring of radius 30
    U = gd.grid.distance([seed], (n, n), metric=H)
    along = U[50, 80]     # a quarter turn along the ring (straight-line distance 42.4)
    across = U[80, 152]   # 42 px radially outwards, crossing the rings
    assert along < 0.6 * across
    path = gd.grid.geodesic_path(U, (50.0, 80.0), metric=H)
    radius = np.hypot(path[:, 0] - c, path[:, 1] - c)
    assert np.abs(radius - 30).max() < 4 and np.linalg.norm(path[-1] - seed) < 2  # round the ring


def test_path_stays_inside_a_3d_tube():
    n = 48
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(float)
    t = np.linspace(0, 1, 400)
    centre = np.stack([4 + 40 * t, 24 + 12 * np.cos(2 * np.pi * t), 24 + 12 * np.sin(2 * np.pi * t)], 1)  # a helix
    from scipy.spatial import cKDTree

    dist_to_axis, _ = cKDTree(centre).query(np.stack([z, y, x], -1).reshape(-1, 3))
    volume = np.exp(-(dist_to_axis.reshape(z.shape) / 2.0) ** 2)  # a bright tube of radius ~2 voxels
    W = metrics.intensity_potential(volume, value=1.0, eps=1e-3)
    U = gd.grid.distance([centre[0]], volume.shape, cost=W)
    path = gd.grid.geodesic_path(U, centre[-1])
    off, _ = cKDTree(centre).query(path)
    assert np.linalg.norm(path[-1] - centre[0]) < 1.5 and off.max() < 2.0
