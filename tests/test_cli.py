"""The geodesia command: info, distance, demo, and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import geodesia as gd
from geodesia.cli import main


@pytest.fixture
def mesh_file(tmp_path):
    path = tmp_path / "torus.obj"
    gd.save(path, gd.examples.torus(12, 8))
    return path


def test_info(mesh_file, capsys):
    assert main(["info", str(mesh_file)]) == 0
    out = capsys.readouterr().out
    assert "genus" in out and "1" in out
    assert main(["info", "--json", str(mesh_file)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["vertices"] == 96 and report["faces"] == 192 and report["genus"] == 1 and report["closed"]


def test_distance_writes_field(mesh_file, tmp_path, capsys):
    out = tmp_path / "d.npy"
    assert main(["distance", str(mesh_file), "--source", "0", "-o", str(out)]) == 0
    np.testing.assert_allclose(np.load(out), gd.distance(gd.load(mesh_file), 0))
    assert "unreachable" in capsys.readouterr().out


def test_distance_circular_update_option(mesh_file, tmp_path):
    out = tmp_path / "d.npy"
    assert main(["distance", str(mesh_file), "-s", "0", "-m", "fast_marching", "--update", "circular", "-o", str(out)]) == 0
    mesh = gd.load(mesh_file)
    np.testing.assert_allclose(np.load(out), gd.FastMarchingSolver(mesh, update="circular").distance(0))
    assert not np.allclose(np.load(out), gd.FastMarchingSolver(mesh).distance(0))
    assert main(["distance", str(mesh_file), "-s", "0", "-m", "graph", "--update", "circular"]) == 1


def test_distance_with_surface_point_and_ply(mesh_file, tmp_path):
    out = tmp_path / "d.ply"
    assert main(["distance", str(mesh_file), "--source-point", "3", "0.2", "0.3", "0.5", "-o", str(out)]) == 0
    assert out.stat().st_size > 0


def test_demo(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    assert main(["demo", "--out-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "error against the smooth-limit geodesic distance" in out
    assert (tmp_path / "demo.png").stat().st_size > 10_000
    assert np.load(tmp_path / "demo_distance.npy").shape == (2562,)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["info", "missing.obj"], "does not exist"),
        (["distance", "MESH", "--source", "9999"], "out of range"),
        (["distance", "MESH"], "at least one --source"),
        (["distance", "MESH", "-s", "0", "-o", "d.unknown"], "unknown"),
    ],
)
def test_errors_are_one_line(mesh_file, tmp_path, argv, message):
    argv = [str(mesh_file) if a == "MESH" else a for a in argv]
    proc = subprocess.run([sys.executable, "-m", "geodesia.cli", *argv], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 1  # a user error
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("geodesia: error:") and message in lines[0]
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("method", ["flip", "correction", "exact"])
def test_path_command_every_shortest_method(mesh_file, tmp_path, method):
    out = tmp_path / "p.npy"
    assert main(["path", str(mesh_file), "-s", "0", "-t", "50", "-m", method, "-o", str(out)]) == 0
    pts = np.load(out)
    exact = gd.ExactSolver(gd.load(mesh_file)).distance(0)[50]
    assert np.linalg.norm(np.diff(pts, axis=0), axis=1).sum() == pytest.approx(exact, rel=1e-6)


def test_remesh_command(tmp_path, capsys):
    src = tmp_path / "sphere.obj"
    gd.save(src, gd.examples.icosphere(3))
    out = tmp_path / "remeshed.ply"
    assert main(["remesh", str(src), "-n", "80", "-o", str(out)]) == 0
    m = gd.load(out)
    assert m.n_vertices >= 80 and m.euler_characteristic == 2 and m.is_manifold
    assert "remeshed to" in capsys.readouterr().out


def test_path_and_pairwise_commands(mesh_file, tmp_path, capsys):
    out = tmp_path / "p.npy"
    assert main(["path", str(mesh_file), "-s", "0", "-t", "50", "-o", str(out)]) == 0
    pts = np.load(out)
    assert pts.shape[1] == 3 and len(pts) >= 2
    assert main(["pairwise", str(mesh_file), "--sources", "0,5,9", "--method", "graph", "-o", str(tmp_path / "d.npy")]) == 0
    D = np.load(tmp_path / "d.npy")
    assert D.shape == (3, 96)
    np.testing.assert_allclose(D[1], gd.distance(gd.load(mesh_file), 5))
    assert "3 x 96" in capsys.readouterr().out


@pytest.mark.parametrize("method", ["exact", "heat", "fast_marching", "virtual_source", "regularized", "graph"])
def test_distance_command_every_method(mesh_file, method, capsys):
    assert main(["distance", str(mesh_file), "-s", "0", "-m", method]) == 0
    assert "96 vertices reached" in capsys.readouterr().out


def test_json_summaries_source_syntax_and_bench(mesh_file, tmp_path, capsys):
    import json

    listing = tmp_path / "sources.txt"
    listing.write_text("0\n5:0.2,0.3,0.5\n")
    assert main(["distance", str(mesh_file), "-s", "@" + str(listing), "-s", "7", "--json"]) == 0
    facts = json.loads(capsys.readouterr().out)
    m = gd.load(mesh_file)
    expected = gd.distance(m, [0, gd.SurfacePoint(5, [0.2, 0.3, 0.5]), 7])
    assert facts["reached"] == m.n_vertices and facts["max"] == pytest.approx(expected.max())
    assert main(["path", str(mesh_file), "-s", "0", "-t", "50", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["length"] > 0
    assert main(["bench", "--mesh", "cylinder", "--methods", "graph,exact", "--json"]) == 0
    rows = {r["method"]: r for r in json.loads(capsys.readouterr().out)["results"]}
    assert rows["exact"]["mean_error"] < 1e-9 < rows["graph"]["mean_error"]
    assert main(["distance", str(mesh_file), "-s", "1:0.5"]) == 1  # a malformed face point: a user error
    assert main(["distance", "--no-such-option"]) == 1
    assert main(["--help"]) == 0
