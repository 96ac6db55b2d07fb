"""Distance matrices and many-mesh jobs on dask.distributed (``pip install geodesia[scale]``).

Each chunk of sources is one task. The mesh is broadcast to the workers once; every worker
process builds its solver on first use and keeps it (heat: one factorisation per worker), so a
task costs only its queries. With a Zarr ``out`` the workers write their blocks into the store
themselves and the client records each finished chunk after its write, so a killed job resumes.
"""

from __future__ import annotations

import contextlib
import hashlib
from typing import Any

import numpy as np

from .errors import InputError

__all__ = ["dask_pairwise", "batch_distances", "local_client"]

# Per worker process: solvers by (mesh digest, method, options).
_SOLVERS: dict = {}


def _distributed():
    try:
        import distributed
    except ImportError:
        raise InputError("client= needs dask.distributed (pip install 'geodesia[scale]')") from None
    return distributed


@contextlib.contextmanager
def local_client(workers: int):
    """A LocalCluster of ``workers`` single-threaded worker processes, closed afterwards."""
    distributed = _distributed()
    with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        yield client


@contextlib.contextmanager
def _client(client: Any, workers: int):
    if isinstance(client, str):
        if client != "local":
            raise InputError(f"client must be a distributed.Client or 'local'; got {client!r}")
        with local_client(workers) as c:
            yield c
    else:
        yield client


def _digest(vertices: np.ndarray, faces: np.ndarray) -> str:
    h = hashlib.sha1(np.ascontiguousarray(vertices).view(np.uint8))
    h.update(np.ascontiguousarray(faces).view(np.uint8))
    return h.hexdigest()


def _worker_solver(payload: dict, method: str, options: dict):
    key = (payload["digest"], method, tuple(sorted(options.items())))
    if key not in _SOLVERS:
        from .apps._solvers import make_solver
        from .mesh import TriangleMesh

        mesh = TriangleMesh(payload["vertices"], payload["faces"])
        _SOLVERS[key] = make_solver(mesh, method, "pairwise_distances", **options)
    return _SOLVERS[key]


def _load_zarr():
    """Imported on every worker before the first task (not inside the first timed one), and a
    worker without zarr is reported up front rather than by a failed chunk."""
    try:
        import zarr  # noqa: F401
    except ImportError:
        raise InputError("pairwise_distances: out= needs zarr on every dask worker (pip install 'geodesia[scale]')") from None


def _task(payload, method, options, k, rows, tgt, limit, out, dtype):
    """One chunk on a worker: its block, written to ``out``, as sparse entries, or returned."""
    from .scale import distance_block, finite_entries

    D = distance_block(_worker_solver(payload, method, options), rows, tgt, limit)
    if out is not None:
        import zarr

        zarr.open_array(out, mode="r+")[k:k + len(D)] = D.astype(dtype, copy=False)
        return k, None
    if limit is not None:
        return k, finite_entries(D, k)
    return k, D


def dask_pairwise(client: Any, mesh, method: str, options: dict, blocks, tgt, limit, out, shape, chunk, dtype,
                  symmetrize, workers: int, progress: bool):
    """`pairwise_distances` with one dask task per chunk (see its docstring)."""
    from .scale import _symmetrize_dense, open_store, sparse_from_blocks

    distributed = _distributed()
    store = open_store(out, shape, chunk, dtype, symmetrize) if out is not None else None
    done = set(store.attrs.get("done", [])) if store is not None else set()
    todo = [(k, rows) for k, rows in blocks if k not in done]
    with _client(client, workers) as c:
        if store is not None:
            c.run(_load_zarr)
        vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        # One future for the whole payload (a scattered dict would scatter each value under its key).
        [payload] = c.scatter([{"vertices": vertices, "faces": faces, "digest": _digest(vertices, faces)}],
                              broadcast=True, hash=False)
        futures = [c.submit(_task, payload, method, dict(options), k, rows, tgt, limit, out, dtype, pure=False)
                   for k, rows in todo]
        if progress:
            distributed.progress(futures)
        results = {}
        for future in distributed.as_completed(futures):
            k, value = future.result()
            if store is not None:  # recorded after the worker's write: a kill never marks a half block
                done.add(k)
                store.attrs["done"] = sorted(done)
            else:
                results[k] = value
    if store is not None:
        return store
    ordered = [results[k] for k, _ in blocks]
    if limit is not None:
        return sparse_from_blocks(ordered, shape, symmetrize)
    return _symmetrize_dense(np.concatenate(ordered).astype(dtype, copy=False), symmetrize)


def _batch_task(path: str, sources, method: str, options: dict):
    """Distances on one mesh file: (path, array, metadata) or (path, None, the error)."""
    import warnings

    from .distance import distance
    from .io import load

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mesh = load(path)
            d = np.stack([distance(mesh, int(s), method=method, **options) for s in sources])
        return path, d, {"n_vertices": mesh.n_vertices, "n_faces": mesh.n_faces, "method": method,
                         "sources": [int(s) for s in sources]}
    except Exception as exc:  # noqa: BLE001 - a bad mesh is reported, never aborts the batch
        return path, None, f"{type(exc).__name__}: {exc}"


def batch_distances(paths, *, sources=(0,), method: str = "fast_marching", out: Any = None, client: Any = None,
                    workers: int | None = None, progress: bool = False, **options: Any) -> dict:
    """Distances from ``sources`` (vertex indices) on many mesh files, one dask task per mesh.

    Returns ``{"results": {path: (len(sources), n_vertices) array}, "errors": {path: message}}``; a
    mesh that fails to load or solve is reported in ``errors`` and skipped. With ``out`` (a Zarr
    path) each result is also stored as a group named after its file, holding the array
    ``distance`` and the mesh's metadata as attributes. ``client``: a ``distributed.Client`` or
    ``"local"`` (default) for a LocalCluster of ``workers`` processes.
    """
    import os

    paths = [str(p) for p in paths]
    if not paths:
        raise InputError("batch_distances: no mesh files given")
    sources = [int(s) for s in np.atleast_1d(sources)]
    workers = workers or os.cpu_count() or 1
    results, errors = {}, {}
    root = None
    if out is not None:
        try:
            import zarr
        except ImportError:
            raise InputError("batch_distances: out= needs zarr (pip install 'geodesia[scale]')") from None
        root = zarr.open_group(out, mode="a")
    distributed = _distributed()
    with _client("local" if client is None else client, workers) as c:
        futures = [c.submit(_batch_task, p, sources, method, dict(options), pure=False) for p in paths]
        if progress:
            distributed.progress(futures)
        for future in distributed.as_completed(futures):
            path, d, meta = future.result()
            if d is None:
                errors[path] = meta
                continue
            results[path] = d
            if root is not None:
                group = root.require_group(os.path.basename(path))
                group.create_array("distance", data=d, overwrite=True)
                group.attrs.update(meta)
    return {"results": results, "errors": errors}
