"""Pluggable sparse factorisation of symmetric positive-definite matrices.

Backends, in the order ``backend="auto"`` tries them: ``cholmod`` (scikit-sparse), ``cholespy``
(``pip install geodesia[fast]``: the fastest solves and batches), ``cvxopt`` (CVXOPT's CHOLMOD:
simplicial below 30k unknowns, solving as fast as cholespy and factorising 2–3× faster;
supernodal above, factorising 3–4× faster but solving 1.5–2× slower; the better choice for
build-once-query-few work; ``pip install geodesia[fast]``), ``pardiso``
(pypardiso, MKL) and ``superlu`` (scipy, always there; COLAMD ordering, which is far faster than
MMD_AT_PLUS_A on mesh matrices). Every `Factor` reports the backend it used. `factorize_many`
factorises several matrices at once. (CVXOPT updates its factors in place, so two matrices of
one pattern cannot share a symbolic analysis there.)
"""

from __future__ import annotations

import importlib.util
import threading
from typing import Callable

import numpy as np
import scipy.sparse as sp

from .errors import InputError, SolverError

__all__ = ["Factor", "factorize", "factorize_many", "available_backends", "BACKENDS"]

BACKENDS = ("cholmod", "cholespy", "cvxopt", "pardiso", "superlu")
_MODULES = {"pardiso": "pypardiso", "cholmod": "sksparse", "cvxopt": "cvxopt", "cholespy": "cholespy",
            "superlu": "scipy"}


def available_backends() -> list[str]:
    """The installed backends, in the order ``"auto"`` tries them."""
    return [b for b in BACKENDS if importlib.util.find_spec(_MODULES[b]) is not None]


class Factor:
    """A factorised SPD matrix: ``solve(b)`` for b of shape (n,) or (n, k)."""

    def __init__(self, backend: str, n: int, solve: Callable[[np.ndarray], np.ndarray]):
        self.backend = backend
        self.n = n
        self._solve = solve

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(b, dtype=np.float64)
        if b.shape[0] != self.n:
            raise InputError(f"Factor.solve: right-hand side has {b.shape[0]} rows, the matrix {self.n}")
        x = self._solve(b)
        if not np.all(np.isfinite(x)):
            raise SolverError(f"{self.backend} solve produced non-finite values (is the matrix positive definite?)")
        return x


def _backend_name(backend: str) -> str:
    if backend == "auto":
        backend = available_backends()[0]
    if backend not in BACKENDS:
        raise InputError(f"factorize: unknown backend {backend!r}; choose from {', '.join(BACKENDS)} or 'auto'")
    if backend not in available_backends():
        raise InputError(f"factorize: backend {backend!r} needs the package {_MODULES[backend]!r}")
    return backend


def factorize(a: sp.spmatrix, backend: str = "auto") -> Factor:
    """Factorise the SPD matrix ``a`` with ``backend`` (see module docs)."""
    return factorize_many([a], backend)[0]


_HOLDS_GIL = ("cholespy", "cvxopt")  # (and serialised by their locks anyway)


def factorize_many(matrices, backend: str = "auto") -> list[Factor]:
    """Factorise each SPD matrix of ``matrices``, concurrently on threads where the backend
    releases the GIL (SuperLU, CHOLMOD, PARDISO)."""
    backend = _backend_name(backend)
    mats = [sp.csc_matrix(a, dtype=np.float64) for a in matrices]
    try:
        if len(mats) == 1 or backend in _HOLDS_GIL:  # threads would only add their start-up cost
            return [_FACTORIZERS[backend](a, a.shape[0]) for a in mats]
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=len(mats)) as pool:
            return list(pool.map(lambda a: _FACTORIZERS[backend](a, a.shape[0]), mats))
    except (RuntimeError, ValueError, ArithmeticError) as exc:
        raise SolverError(f"factorize: {backend} failed ({exc})") from None


def _superlu(a: sp.csc_matrix, n: int) -> Factor:
    from scipy.sparse.linalg import splu

    lu = splu(a, permc_spec="COLAMD")
    return Factor("superlu", n, lu.solve)


# cholespy's CSC input path reallocates the index and value buffers it is handed (numpy's memory:
# a use-after-free under AddressSanitizer); its COO path copies them, so it is the one used. The
# lock keeps its calls one at a time: its CHOLMOD state is not documented as thread-safe.
_CHOLESPY_LOCK = threading.Lock()


def _cholespy(a: sp.csc_matrix, n: int) -> Factor:
    from cholespy import CholeskySolverD, MatrixType

    coo = a.tocoo()
    rows, cols, data = coo.row.astype(np.int32), coo.col.astype(np.int32), np.ascontiguousarray(coo.data)
    with _CHOLESPY_LOCK:
        chol = CholeskySolverD(n, rows, cols, data, MatrixType.COO)

    def solve(b: np.ndarray) -> np.ndarray:
        x = np.empty_like(b)
        with _CHOLESPY_LOCK:
            chol.solve(b, x)
        return x

    return Factor("cholespy", n, solve)


# CVXOPT's CHOLMOD keeps one global `Common` and options dict: one call at a time.
_CVXOPT_LOCK = threading.Lock()


def _strictly_diagonally_dominant(a: sp.spmatrix) -> bool:
    d = a.diagonal()
    off = np.asarray(abs(a).sum(axis=1)).ravel() - np.abs(d)
    return bool(np.all(d > off))


def _cvxopt(a: sp.csc_matrix, n: int) -> Factor:
    import cvxopt
    from cvxopt import cholmod

    coo = sp.tril(a).tocoo()
    A = cvxopt.spmatrix(cvxopt.matrix(np.ascontiguousarray(coo.data)), cvxopt.matrix(coo.row.astype(np.int64)),
                        cvxopt.matrix(coo.col.astype(np.int64)), a.shape)
    # Simplicial below 30k unknowns: its solves match cholespy's (supernodal ones are 1.5-2x
    # slower there) and its factorisation is still 2-3x faster; above, supernodal factorises twice
    # as fast as simplicial (measured on the shared meshes' heat matrices). CVXOPT's simplicial
    # factor is LDLᵀ, which does not refuse indefinite matrices: it is used only where strict
    # diagonal dominance with a positive diagonal proves A positive definite (Gershgorin).
    simplicial = n < 30_000 and _strictly_diagonally_dominant(a)
    with _CVXOPT_LOCK:
        cholmod.options["supernodal"] = 0 if simplicial else 2
        F = cholmod.symbolic(A, uplo="L")
        cholmod.numeric(A, F)  # supernodal: ArithmeticError when A is not positive definite

    def solve(b: np.ndarray) -> np.ndarray:
        B = cvxopt.matrix(np.asfortranarray(b))  # a copy, solved in place
        with _CVXOPT_LOCK:
            cholmod.solve(F, B)
        return np.array(B).reshape(b.shape)

    return Factor("cvxopt", n, solve)


def _cholmod(a: sp.csc_matrix, n: int) -> Factor:
    from sksparse.cholmod import cholesky

    return Factor("cholmod", n, cholesky(a))


def _pardiso(a: sp.csc_matrix, n: int) -> Factor:
    import pypardiso

    csr = a.tocsr()
    solver = pypardiso.PyPardisoSolver()
    solver.factorize(csr)
    return Factor("pardiso", n, lambda b: solver.solve(csr, b))


_FACTORIZERS = {"superlu": _superlu, "cholespy": _cholespy, "cholmod": _cholmod, "pardiso": _pardiso,
                "cvxopt": _cvxopt}
