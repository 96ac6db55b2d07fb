"""Progress bars: tqdm when installed, a one-line counter otherwise; off unless asked for."""

from __future__ import annotations

import builtins
import io

import numpy as np
import pytest

import geodesia as gd
from geodesia import cli
from geodesia._progress import progress_bar


def test_line_counter_without_tqdm(monkeypatch):
    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name == "tqdm":
            raise ImportError("no tqdm here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    stream = io.StringIO()
    with progress_bar(4, "rows", True, stream=stream) as bar:
        for _ in range(4):
            bar.update(1)
    text = stream.getvalue()
    assert text.startswith("\rrows: 0/4 (0%)") and "rows: 4/4 (100%)" in text and text.endswith("\n")


def test_tqdm_bar_and_silence():
    pytest.importorskip("tqdm")
    stream = io.StringIO()
    with progress_bar(3, "samples", True, stream=stream) as bar:
        bar.update(2)
        bar.total += 1
        bar.update(2)
    assert "samples" in stream.getvalue() and "4/4" in stream.getvalue()
    quiet = io.StringIO()
    with progress_bar(3, "samples", False, stream=quiet) as bar:
        bar.update(3)
    assert quiet.getvalue() == ""


def test_pairwise_and_remesh_report_progress(capsys):
    mesh = gd.examples.icosphere(2)
    D = gd.pairwise_distances(mesh, [0, 1, 2, 3], method="graph", chunk=1, progress=True)
    assert D.shape == (4, mesh.n_vertices)
    assert "source rows" in capsys.readouterr().err
    gd.pairwise_distances(mesh, [0, 1], method="graph")  # default: silent
    assert capsys.readouterr().err == ""
    r = gd.geodesic_remesh(mesh, 20, progress=True)
    err = capsys.readouterr().err
    assert "samples" in err and f"{len(r.samples)}/{len(r.samples)}" in err


def test_cli_progress_flags_and_epsilon(capsys, tmp_path):
    assert cli.main(["bench", "--mesh", "cone", "--methods", "graph,exact", "--progress"]) == 0
    assert "methods" in capsys.readouterr().err
    assert cli.main(["bench", "--mesh", "cone", "--methods", "graph", "--no-progress"]) == 0
    assert capsys.readouterr().err == ""
    mesh_file = tmp_path / "sphere.obj"
    gd.save(mesh_file, gd.examples.icosphere(3))
    out = tmp_path / "d.npy"
    assert cli.main(["distance", str(mesh_file), "-s", "0", "-m", "exact", "--epsilon", "1e-3", "-o", str(out)]) == 0
    d = np.load(out)
    exact = gd.ExactSolver(gd.examples.icosphere(3)).distance(0)
    ok = exact > 0
    assert np.max(np.abs(d[ok] - exact[ok]) / exact[ok]) <= 1e-3
    assert cli.main(["distance", str(mesh_file), "-s", "0", "-m", "heat", "--epsilon", "1e-3"]) == 1
    assert "--epsilon" in capsys.readouterr().err
    assert cli.main(["bench", "--methods", "nope"]) == 1
