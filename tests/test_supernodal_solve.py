"""Our supernodal triangular solves on CHOLMOD's factors (CVXOPT backend): many right-hand sides
at once, against scipy's sparse LU, and the C++ checks on the factor it is handed."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import geodesia as gd
from geodesia import _core

pytest.importorskip("cvxopt")


def _spd(n, density, seed, dense=False):
    rng = np.random.default_rng(seed)
    if dense:
        R = rng.normal(size=(n, n))
        return sp.csc_matrix(R @ R.T + n * np.eye(n))
    R = sp.random(n, n, density=density, random_state=seed)
    return (R @ R.T + 0.1 * sp.eye(n)).tocsc()


@pytest.mark.parametrize("simplicial", [True, False])
@pytest.mark.parametrize("n, density, dense", [(1, 1.0, False), (300, 0.02, False), (2000, 0.002, False), (300, 1, True)])
@pytest.mark.parametrize("k", [1, 2, 37])
def test_solves_equal_a_sparse_lu(simplicial, n, density, dense, k):
    """k = 37: two 16-wide register blocks and a remainder; the dense matrix is one supernode
    wider than the 128-column cap, split."""
    from geodesia.linalg import _cvxopt_factor, _cvxopt_solver, _to_cvxopt

    A = _spd(n, density, n, dense)
    if simplicial:
        A = (A + sp.diags(np.asarray(abs(A).sum(axis=1)).ravel())).tocsc()  # LDLᵀ needs dominance
    f = _cvxopt_solver(_cvxopt_factor(_to_cvxopt(A), simplicial), n, simplicial)
    B = np.random.default_rng(k).normal(size=(n, k))
    ref = spla.splu(A).solve(B)
    np.testing.assert_allclose(f.solve(B), ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
    np.testing.assert_allclose(f.solve(B[:, 0]), ref[:, 0], rtol=1e-9, atol=1e-9 * np.abs(ref).max())


@pytest.mark.parametrize("simplicial", [True, False])
def test_sparse_right_hand_sides_skip_zero_blocks(simplicial):
    """A right-hand side with a few nonzero rows (the heat method's initial heat) sweeps only
    their paths to the root in the forward solve, with the dense sweep's answer; a zero column
    stays zero."""
    from geodesia.linalg import _CvxoptFactor, _cvxopt_factor, _to_cvxopt

    n = 2000
    A = _spd(n, 0.002, 5)
    if simplicial:
        A = (A + sp.diags(np.asarray(abs(A).sum(axis=1)).ravel())).tocsc()
    f = _CvxoptFactor(_cvxopt_factor(_to_cvxopt(A), simplicial), n, simplicial)
    B = np.zeros((n, 3))
    B[[7, 1500], 0] = [1.0, -2.0]
    B[42, 1] = 3.0  # column 2 stays zero
    x = f.steps(B, "pfdbu")  # three columns: our solves
    ref = spla.splu(A).solve(B)
    np.testing.assert_allclose(x, ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())
    assert np.all(x[:, 2] == 0.0)


def test_the_factor_is_checked():
    one = np.array([0], dtype=np.int64)
    ok = dict(colptr=np.array([0, 2, 3], dtype=np.int64), rowind=np.array([0, 1, 1], dtype=np.int32),
              values=np.array([2.0, 0.5, 3.0]), perm=np.array([1, 0], dtype=np.int64), unit_diagonal=False)
    f = _core.SupernodalFactor(**ok)
    assert f.n == 2 and f.n_supernodes == 1
    L = np.array([[2.0, 0], [0.5, 3.0]])
    b = np.array([[1.0], [2.0]])
    x = f.apply(b)  # A = Pᵀ L Lᵀ P with P swapping the two rows
    P = np.eye(2)[[1, 0]]
    np.testing.assert_allclose(P.T @ L @ L.T @ P @ x, b)
    bad = [
        dict(perm=np.array([0, 0], dtype=np.int64)),                        # not a permutation
        dict(rowind=np.array([1, 0, 1], dtype=np.int32)),                   # column 0 not on its diagonal
        dict(values=np.array([-2.0, 0.5, 3.0])),                            # not positive definite
        dict(rowind=np.array([0, 5, 1], dtype=np.int32)),                   # row out of range
        dict(colptr=np.array([0, 2], dtype=np.int64)),                      # wrong length
        dict(colptr=np.array([0, 3, 3], dtype=np.int64)),                   # empty column
        dict(values=np.array([2.0, 0.5])),                                  # lengths differ
    ]
    for change in bad:
        with pytest.raises(ValueError, match="factor"):
            _core.SupernodalFactor(**{**ok, **change})
    with pytest.raises(ValueError, match="rows"):
        f.apply(np.ones((3, 1)))
    with pytest.raises(ValueError, match="steps"):
        f.apply(b, "x")
    assert _core.SupernodalFactor(one[:1] * 0, one[:0].astype(np.int32), np.zeros(0), one[:0], False).n == 0


def test_heat_batches_on_one_component_take_the_plain_path():
    """The one-component, all-referenced batch shortcut equals the general per-query path."""
    m = gd.examples.icosphere(3)
    s = gd.HeatSolver(m)
    queries = [0, 7, 100, 0]
    fast = s.distance_batch(queries)
    general = s.distance_batch([[q] for q in queries])
    np.testing.assert_allclose(fast, general, rtol=0, atol=1e-12)
    assert np.all(fast[np.arange(4), queries] == 0) and np.all(fast >= 0)


def test_large_batches_permute_in_place():
    """Above 2²⁰ entries the rows are permuted in place, cycle by cycle."""
    from geodesia.linalg import _cvxopt_factor, _cvxopt_solver, _to_cvxopt

    n, k = 1500, 800
    A = _spd(n, 0.003, 7)
    f = _cvxopt_solver(_cvxopt_factor(_to_cvxopt(A), False), n, False)
    B = np.random.default_rng(3).normal(size=(n, k))
    np.testing.assert_allclose(A @ f.solve(B), B, atol=1e-8)


@pytest.mark.parametrize("dominant", [True, False])
def test_single_solves_before_the_first_batch_agree_with_ours(dominant):
    """One right-hand side at a time stays on CVXOPT's solve (step by step for the nested
    factor); the first batch switches to ours: both give the same numbers."""
    n = 400
    A = _spd(n, 0.02, 11)
    if dominant:
        A = (A + sp.diags(np.asarray(abs(A).sum(axis=1)).ravel())).tocsc()
    inner = np.arange(7, n)  # 7 left out: one shared factor (`NestedFactor.shared`)
    b = np.random.default_rng(5).normal(size=n)
    for make in (lambda: gd.linalg.factorize(A, "cvxopt"), lambda: gd.linalg.factorize_nested(A, inner, "cvxopt")):
        before, after = make(), make()
        assert getattr(before, "shared", True)
        solve = (lambda f, x: f.solve(x)) if isinstance(before, gd.linalg.Factor) else (lambda f, x: f.solve_mean(x))
        first = solve(before, b)  # CVXOPT
        batch = solve(after, np.stack([b, 2 * b], axis=1))  # ours from here on
        np.testing.assert_allclose(first, batch[:, 0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(solve(after, b), first, rtol=1e-10, atol=1e-12)
