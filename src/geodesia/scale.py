"""Many distances at once: distance matrices between vertex sets, dense, sparse or in a Zarr store.

Rows are sources, columns targets. Work is split into chunks of sources; the C++ propagations
release the GIL, so chunks run on threads in one process (one solver shared, built once). The
heat method instead solves each chunk as one multi-right-hand-side batch. With ``out=`` a Zarr
store (``pip install geodesia[scale]``), every finished chunk is written straight into it and
recorded, so a re-run with the same store skips what is done: a killed job resumes.
"""

from __future__ import annotations

import os
import warnings
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import scipy.sparse as sp

from .apps._solvers import make_solver, supports_max_distance
from ._memory import require_memory
from ._progress import progress_bar
from .errors import GeodesiaWarning, InputError
from .mesh import TriangleMesh

__all__ = ["pairwise_distances"]


def _vertex_list(mesh: TriangleMesh, value: Any, name: str) -> np.ndarray:
    if value is None:
        return np.arange(mesh.n_vertices, dtype=np.int64)
    v = np.asarray(value)
    if v.ndim != 1 or v.dtype == bool or not np.issubdtype(v.dtype, np.integer) or len(v) == 0:
        raise InputError(f"pairwise_distances: {name} must be a non-empty 1-D array of vertex indices")
    bad = (v < 0) | (v >= mesh.n_vertices)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"pairwise_distances: {name}[{i}]={v[i]} is out of range for {mesh.n_vertices} vertices")
    return v.astype(np.int64)


def pairwise_distances(mesh: TriangleMesh, sources: Any = None, targets: Any = None, *, method: str = "exact",
                       max_distance: float | None = None, symmetrize: str | None = None, out: Any = None,
                       chunk: int | None = None, workers: int | None = None, dtype: Any = np.float64,
                       client: Any = None, progress: bool = False, **options: Any):
    """Distances from each of ``sources`` (rows) to each of ``targets`` (columns).

    Parameters
    ----------
    sources, targets : vertex indices (default: all vertices).
    method : any distance method (``gd.distance``'s names); ``options`` go to its solver.
    max_distance : return a ``scipy.sparse.csr_matrix`` holding only distances ≤ it (explicit
        zeros kept on the diagonal); the propagations stop there, so the work is local.
    symmetrize : ``"min"`` or ``"mean"`` of D and Dᵀ (sources must equal targets), for methods that
        are not exactly symmetric (heat, fast marching, virtual sources); exact and graph
        distances are symmetric already.
    out : a path or Zarr store: the dense result is written there chunk by chunk (``dtype``), with
        the finished chunks recorded in its attributes so a re-run resumes; the Zarr array is
        returned.
    chunk : sources per task (and Zarr chunk rows). Default: 64 for the heat method (one batched
        solve per chunk), else at most 64 and small enough for four chunks per worker, so a
        few sources still keep every worker busy. ``workers``: threads (default: the CPU count).
    client : run the chunks as dask.distributed tasks (``pip install geodesia[scale]``): a
        ``distributed.Client`` (any cluster: every worker must reach ``out``), or ``"local"`` for a
        ``LocalCluster`` of ``workers`` single-threaded processes started for this call. Each worker
        process builds the solver once and reuses it; with ``out`` the workers write their blocks
        straight into the store.
    progress : a progress bar on stderr over the source rows (tqdm when installed, else a
        one-line counter; dask's own bar with ``client``).

    Memory: the dense matrix (or one chunk × targets block per worker when writing to Zarr), plus
    one solver per thread pool or worker process.
    """
    where = "pairwise_distances"
    if not isinstance(mesh, TriangleMesh):
        raise InputError(f"{where}: mesh must be a TriangleMesh; got {type(mesh).__name__}")
    src = _vertex_list(mesh, sources, "sources")
    tgt = _vertex_list(mesh, targets, "targets")
    if symmetrize not in (None, "min", "mean"):
        raise InputError(f"{where}: symmetrize must be None, 'min' or 'mean'; got {symmetrize!r}")
    if symmetrize and not np.array_equal(src, tgt):
        raise InputError(f"{where}: symmetrize needs the same sources and targets")
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1):
        raise InputError(f"{where}: chunk must be None or an integer >= 1; got {chunk!r}")
    if max_distance is not None and out is not None:
        raise InputError(f"{where}: max_distance (sparse result) and out (dense Zarr) exclude each other")
    limit = None if max_distance is None else float(max_distance)
    if limit is not None and not limit >= 0:
        raise InputError(f"{where}: max_distance must be >= 0; got {max_distance!r}")
    workers = workers or os.cpu_count() or 1
    if chunk is None:
        chunk = 64 if method == "heat" else max(1, min(64, -(-len(src) // (4 * workers))))
    if method == "exact" and "threads" not in options and (workers > 1 or client is not None):
        options = {**options, "threads": 1}  # the chunks already keep the cores busy
    blocks = [(k, src[k:k + chunk]) for k in range(0, len(src), chunk)]
    if client is not None:  # dask.distributed: one task per chunk, one solver per worker process
        from .scale_dask import dask_pairwise

        return dask_pairwise(client, mesh, method, options, blocks, tgt, limit, out, (len(src), len(tgt)), chunk,
                             dtype, symmetrize, workers, progress)
    solver = make_solver(mesh, method, where, **options)

    def run_block(rows: np.ndarray) -> np.ndarray:
        return distance_block(solver, rows, tgt, limit)

    threads = 1 if hasattr(solver, "distance_batch") else workers
    if out is not None:
        return _to_zarr(out, blocks, run_block, (len(src), len(tgt)), chunk, dtype, threads, symmetrize, progress)
    if limit is None:  # the dense matrix (and its float64 blocks) must fit
        require_memory(len(src) * len(tgt) * (8 + np.dtype(dtype).itemsize), where,
                       f"a dense {len(src)} x {len(tgt)} matrix", "pass out= (a Zarr store) or max_distance=")
    with ThreadPoolExecutor(max_workers=threads) as pool, progress_bar(len(src), "source rows", progress) as bar:
        parts = []
        for (_, rows), part in zip(blocks, pool.map(lambda b: run_block(b[1]), blocks)):
            parts.append(part)
            bar.update(len(rows))
    if limit is not None:
        return sparse_from_blocks([finite_entries(P, k) for (k, _), P in zip(blocks, parts)],
                                  (len(src), len(tgt)), symmetrize)
    D = np.concatenate(parts).astype(dtype, copy=False)
    return _symmetrize_dense(D, symmetrize)


def distance_block(solver: Any, rows: np.ndarray, tgt: np.ndarray, limit: float | None) -> np.ndarray:
    """The (len(rows), len(tgt)) block; beyond ``limit`` inf (heat: one multi-RHS solve)."""
    if hasattr(solver, "distance_batch"):
        D = solver.distance_batch([int(s) for s in rows])
    elif limit is not None and supports_max_distance(solver):
        D = np.stack([solver.distance(int(s), max_distance=limit) for s in rows])
    else:
        D = np.stack([solver.distance(int(s)) for s in rows])
    D = D[:, tgt]
    if limit is not None:
        D = np.where(D <= limit, D, np.inf)
    return D


def finite_entries(P: np.ndarray, row0: int):
    """(values, rows, cols) of a block's finite entries, rows offset by ``row0``."""
    r, c = np.nonzero(np.isfinite(P))
    return P[r, c], r + row0, c


def sparse_from_blocks(entries, shape, symmetrize) -> sp.csr_matrix:
    """One CSR matrix from per-block COO pieces; explicit zeros (the sources) are kept."""
    data = np.concatenate([e[0] for e in entries])
    rows = np.concatenate([e[1] for e in entries])
    cols = np.concatenate([e[2] for e in entries])
    return _symmetrize_sparse(sp.csr_matrix((data, (rows, cols)), shape=shape), symmetrize)


def _symmetrize_dense(D: np.ndarray, how: str | None) -> np.ndarray:
    if how == "min":
        return np.minimum(D, D.T)
    if how == "mean":
        return 0.5 * (D + D.T)
    return D


def _symmetrize_sparse(M: sp.csr_matrix, how: str | None) -> sp.csr_matrix:
    if how is None:
        return M
    # Entries present on one side only keep their value (the other side was beyond max_distance).
    both = M.minimum(M.T) if how == "min" else (M + M.T) * 0.5
    one_sided = (M != 0).astype(int) - (M.T != 0).astype(int)
    if how == "mean" and one_sided.nnz:
        warnings.warn("pairwise_distances: entries beyond max_distance on one side only were halved; "
                      "use symmetrize='min'", GeodesiaWarning, stacklevel=3)
    return sp.csr_matrix(both)


def open_store(out: Any, shape, chunk: int, dtype, symmetrize):
    """The Zarr array at ``out`` (created when absent), with its ``done`` chunk list."""
    try:
        import zarr
    except ImportError:
        raise InputError("pairwise_distances: out= needs zarr (pip install 'geodesia[scale]')") from None
    if symmetrize:
        raise InputError("pairwise_distances: symmetrize is not supported with out= (symmetrize when reading)")
    try:
        z = zarr.open_array(out, mode="r+")
    except Exception:  # no store there yet (zarr raises different errors across versions)
        z = zarr.open_array(out, mode="w", shape=shape, chunks=(chunk, shape[1]), dtype=dtype, fill_value=np.nan)
        z.attrs["done"] = []
    if tuple(z.shape) != shape:
        raise InputError(f"pairwise_distances: the store at {out!r} holds shape {tuple(z.shape)}, not {shape}")
    return z


def _to_zarr(out: Any, blocks, run_block, shape, chunk: int, dtype, threads: int, symmetrize, progress: bool = False):
    z = open_store(out, shape, chunk, dtype, symmetrize)
    done = set(z.attrs.get("done", []))
    todo = [(k, rows) for k, rows in blocks if k not in done]
    with ThreadPoolExecutor(max_workers=threads) as pool, \
            progress_bar(sum(len(rows) for _, rows in todo), "source rows", progress) as bar:
        for k, block in zip([k for k, _ in todo], pool.map(lambda b: run_block(b[1]), todo)):
            z[k:k + len(block)] = block.astype(dtype, copy=False)
            done.add(k)
            z.attrs["done"] = sorted(done)  # recorded after the write: a kill never marks a half block
            bar.update(len(block))
    return z
