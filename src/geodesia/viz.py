"""Pictures of fields on meshes: a PNG (matplotlib) and an offline interactive HTML view (plotly).

Both are optional extras (``pip install geodesia[viz]``); `isolines` is plain numpy.
"""

from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np

from .errors import InputError
from .mesh import TriangleMesh
from .results import Path

__all__ = ["isolines", "render_png", "show"]


def _as_field(mesh: TriangleMesh, field: Any, where: str) -> np.ndarray:
    f = np.asarray(field, dtype=np.float64)
    if f.shape != (mesh.n_vertices,):
        raise InputError(f"{where}: field must have shape ({mesh.n_vertices},); got {f.shape}")
    return f


def isolines(mesh: TriangleMesh, field: Any, levels: int | Sequence[float] = 12) -> list[np.ndarray]:
    """Level sets of a piecewise-linear vertex field, as one (k, 2, 3) array of segments per level.

    Faces touching a non-finite value are skipped. ``levels`` is a count (evenly spaced over the
    finite range, ends excluded) or explicit values.
    """
    return [seg for seg, _ in _isoline_segments(mesh, _as_field(mesh, field, "isolines"), levels)]


def _isoline_segments(mesh: TriangleMesh, f: np.ndarray, levels: int | Sequence[float]):
    """Yield (segments (k, 2, 3), face index (k,)) per level."""
    finite = np.isfinite(f)
    if not finite.any():
        return
    if np.isscalar(levels):
        lo, hi = f[finite].min(), f[finite].max()
        levels = np.linspace(lo, hi, int(levels) + 2)[1:-1]
    face_ids = np.flatnonzero(np.all(finite[mesh.faces], axis=1))
    vals = f[mesh.faces[face_ids]]  # (m, 3)
    pos = mesh.vertices[mesh.faces[face_ids]]  # (m, 3, 3)
    for level in np.asarray(levels, dtype=float):
        above = vals >= level
        crossing = above.any(axis=1) & ~above.all(axis=1)
        v, p, a = vals[crossing], pos[crossing], above[crossing]
        cuts, ends = [], []
        for i in range(3):  # exactly two edges of a crossing face change sign
            j = (i + 1) % 3
            cut = a[:, i] != a[:, j]
            t = np.where(cut, (level - v[:, i]) / np.where(cut, v[:, j] - v[:, i], 1.0), 0.0)
            cuts.append(cut)
            ends.append(p[:, i] + t[:, None] * (p[:, j] - p[:, i]))
        order = np.argsort(~np.stack(cuts, 1), axis=1, kind="stable")[:, :2]
        seg = np.take_along_axis(np.stack(ends, 1), order[:, :, None], axis=1)
        yield seg, face_ids[crossing]


def _view_axes(elev: float, azim: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Screen right, screen up and towards-the-viewer unit vectors of an orthographic camera."""
    e, a = np.radians(elev), np.radians(azim)
    toward = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    return right, np.cross(toward, right), toward


def render_png(mesh: TriangleMesh, field: Any = None, out: str | os.PathLike = "geodesia.png", *,
               paths: Sequence[Path] = (), levels: int = 12, cmap: str = "viridis", elev: float = 25,
               azim: float = -60, size: tuple[int, int] = (800, 700)) -> str:
    """Render the mesh coloured by ``field``, with isolines and ``paths``, to a PNG file.

    An orthographic view from (``elev``, ``azim``) degrees, faces painted back to front with
    Lambert shading; isolines are drawn on faces turned towards the viewer.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import LineCollection, PolyCollection
    except ImportError:
        raise InputError("render_png needs matplotlib (pip install 'geodesia[viz]')") from None
    right, up, toward = _view_axes(elev, azim)
    screen = np.stack([mesh.vertices @ right, mesh.vertices @ up], 1)
    depth = (mesh.vertices @ toward)[mesh.faces].mean(axis=1)
    order = np.argsort(depth)  # far faces first
    facing = mesh.face_normals @ toward
    shade = 0.45 + 0.55 * np.abs(facing)
    fig, ax = plt.subplots(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    if field is not None:
        f = _as_field(mesh, field, "render_png")
        face_value = f[mesh.faces].mean(axis=1)
        finite = np.isfinite(face_value)
        lo, hi = (face_value[finite].min(), face_value[finite].max()) if finite.any() else (0.0, 1.0)
        norm = matplotlib.colors.Normalize(lo, hi)
        colors = matplotlib.colormaps[cmap](norm(np.where(finite, face_value, lo)))
        colors[~finite, :3] = 0.7
    else:
        colors = np.tile([0.8, 0.8, 0.85, 1.0], (mesh.n_faces, 1))
    colors[:, :3] *= shade[:, None]
    polys = PolyCollection(screen[mesh.faces[order]], facecolors=colors[order], edgecolors=colors[order],
                           linewidths=0.3)
    ax.add_collection(polys)
    if field is not None:
        for seg, faces in _isoline_segments(mesh, f, levels):
            visible = facing[faces] > 0
            seg2 = np.stack([seg[visible] @ right, seg[visible] @ up], -1)
            ax.add_collection(LineCollection(seg2, colors="k", linewidths=0.7))
        fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.7, label="distance")
    for path in paths:
        ax.plot(path.points @ right, path.points @ up, color="red", linewidth=2)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return str(out)


def decimate_for_display(mesh: TriangleMesh, field: np.ndarray | None, max_faces: int):
    """A coarser copy for display only (vertex clustering on a grid, fields averaged per cluster)
    when ``mesh`` has more than ``max_faces`` faces; else the mesh itself. Returns (V, F, field)."""
    v, f = mesh.vertices, mesh.faces
    if mesh.n_faces <= max_faces:
        return v, f, field
    lo, hi = v.min(0), v.max(0)
    cells = max(8, int(np.sqrt(max_faces / 2)))  # about 2 cells² faces on a closed surface
    key = np.floor((v - lo) / max(float(np.max(hi - lo)), 1e-300) * cells).astype(np.int64)
    cid = np.unique(key, axis=0, return_inverse=True)[1].reshape(-1)
    k = int(cid.max()) + 1
    count = np.bincount(cid, minlength=k)
    nv = np.stack([np.bincount(cid, weights=v[:, c], minlength=k) for c in range(3)], 1) / count[:, None]
    nf = cid[f]
    keep = (nf[:, 0] != nf[:, 1]) & (nf[:, 1] != nf[:, 2]) & (nf[:, 0] != nf[:, 2])
    nf = np.unique(nf[keep], axis=0)
    nfield = None
    if field is not None:
        finite = np.isfinite(field)
        total = np.bincount(cid[finite], weights=field[finite], minlength=k)
        n_finite = np.bincount(cid[finite], minlength=k)
        nfield = np.where(n_finite > 0, total / np.maximum(n_finite, 1), np.nan)
    return nv, nf, nfield


def show(mesh: TriangleMesh, field: Any = None, out: str | os.PathLike = "geodesia.html", *,
         paths: Sequence[Path] = (), sources: Any = (), levels: int = 12, colorscale: str = "Viridis",
         title: str | None = None, max_faces: int = 200_000) -> str:
    """Write a self-contained interactive HTML view (plotly with its JavaScript embedded: no network
    at view time) and return its path: the mesh coloured by ``field`` with a colour bar, isolines
    (marching triangles on the piecewise-linear field, computed here), ``sources`` (vertex indices)
    as markers, ``paths`` as thick lines, and hover with vertex index and value. Meshes above
    ``max_faces`` are decimated *for display only* (vertex clustering; isolines and values come
    from the full data) and the page says so."""
    try:
        import plotly.graph_objects as go
    except ImportError:
        raise InputError("show needs plotly (pip install 'geodesia[viz]')") from None
    d = None if field is None else _as_field(mesh, field, "show")
    v, f, shown = decimate_for_display(mesh, d, max_faces)
    decimated = len(f) != mesh.n_faces
    mesh_kw: dict[str, Any] = dict(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2])
    traces = []
    if d is not None:
        shown = np.where(np.isfinite(shown), shown, np.nan)
        label = "cluster" if decimated else "vertex"
        text = [f"{label} {i}: {x:.6g}" for i, x in enumerate(shown)]
        traces.append(go.Mesh3d(**mesh_kw, intensity=shown, colorscale=colorscale, colorbar=dict(title="distance"),
                                text=text, hoverinfo="text"))
        for seg in isolines(mesh, d, levels):
            xyz = np.concatenate([seg, np.full((len(seg), 1, 3), np.nan)], axis=1).reshape(-1, 3)
            traces.append(go.Scatter3d(x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="lines",
                                       line=dict(color="black", width=2), showlegend=False, hoverinfo="skip"))
    else:
        traces.append(go.Mesh3d(**mesh_kw, color="lightgray",
                                text=[f"{'cluster' if decimated else 'vertex'} {i}" for i in range(len(v))],
                                hoverinfo="text"))
    for path in paths:
        p = path.points
        traces.append(go.Scatter3d(x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="lines",
                                   line=dict(color="red", width=6), name=f"path ({path.length:.4g})"))
    src = np.atleast_1d(np.asarray(sources, dtype=np.int64)) if len(np.atleast_1d(sources)) else np.zeros(0, int)
    if len(src):
        if src.min() < 0 or src.max() >= mesh.n_vertices:
            raise InputError(f"show: sources must be vertex indices in [0, {mesh.n_vertices})")
        q = mesh.vertices[src]
        traces.append(go.Scatter3d(x=q[:, 0], y=q[:, 1], z=q[:, 2], mode="markers", name="sources",
                                   marker=dict(size=6, color="red"), text=[f"source {s}" for s in src],
                                   hoverinfo="text"))
    fig = go.Figure(traces)
    heading = title or ""
    if decimated:
        heading += f" (display decimated to {len(f)} of {mesh.n_faces} faces; values and isolines from the full mesh)"
    fig.update_layout(scene=dict(aspectmode="data"), margin=dict(l=0, r=0, t=30 if heading else 0, b=0),
                      title=dict(text=heading.strip()) if heading else None)
    fig.write_html(str(out), include_plotlyjs=True, full_html=True)
    return str(out)
