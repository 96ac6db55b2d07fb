"""The interactive view in a real browser: headless Chromium opens the offline page, draws the
mesh (several distinct colours where it is) and logs no JavaScript errors. Skipped cleanly where
Chromium is not installed (.ci/run installs it from Debian's packages when it can)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import geodesia as gd

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
pytest.importorskip("plotly")


def _screenshot(page: Path, png: Path, tmp: Path) -> str:
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           f"--user-data-dir={tmp / 'profile'}", "--enable-logging=stderr", "--v=0", "--virtual-time-budget=8000",
           "--window-size=1000,800", f"--screenshot={png}", page.as_uri()]
    # The browser must not inherit a sanitizer preload (tools/sanitize.sh runs the suite under one).
    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    return proc.stderr


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt-get install chromium)")
@pytest.mark.parametrize("decimate", [False, True])
def test_view_renders_in_headless_chromium(tmp_path, decimate):
    from matplotlib import image

    mesh = gd.examples.torus(64, 32)
    d = gd.distance(mesh, 0, method="heat")
    page = Path(gd.viz.show(mesh, d, tmp_path / "view.html", sources=[0],
                            paths=[gd.geodesic_path(mesh, 0, 700, method="exact")],
                            max_faces=1000 if decimate else 200_000))
    html = page.read_text()
    assert re.search(r"<script[^>]*\bsrc=[\"']https?:", html) is None  # offline: the library is embedded
    assert ("display decimated" in html) == decimate
    png = tmp_path / "view.png"
    log = _screenshot(page, png, tmp_path)
    assert png.exists(), log[-2000:]
    artefacts = os.environ.get("GEODESIA_ARTIFACTS")
    if artefacts:  # keep the screenshot
        Path(artefacts).mkdir(parents=True, exist_ok=True)
        shutil.copy(png, Path(artefacts) / f"view{'-decimated' if decimate else ''}.png")
    errors = [line for line in log.splitlines() if "Uncaught" in line or ("CONSOLE" in line and "rror" in line)]
    assert not errors, errors
    img = image.imread(png)[..., :3]
    h, w = img.shape[:2]
    centre = img[h // 4: 3 * h // 4, w // 4: 3 * w // 4].reshape(-1, 3)
    colours = np.unique((centre * 255).astype(np.uint8), axis=0)
    assert len(colours) > 50, "the canvas looks blank"


def test_view_command_writes_an_offline_page(tmp_path, capsys):
    from geodesia.cli import main

    src = tmp_path / "sphere.obj"
    gd.save(src, gd.examples.icosphere(3))
    out = tmp_path / "v.html"
    assert main(["view", str(src), "-s", "0", "--path", "0", "100", "-o", str(out)]) == 0
    html = out.read_text()
    assert "vertex 0:" in html and "sources" in html and "path (" in html
    assert "wrote" in capsys.readouterr().out


SHARED = ["spot.obj", "truck.obj", "fertility.off", "fandisk.obj", "face.obj", "stanford-bunny.obj",
          "armadillo.obj", "nefertiti.obj", "ogre.obj", "macaque_147k.ply"]


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt-get install chromium)")
@pytest.mark.parametrize("name", SHARED)
def test_geodesia_view_of_every_shared_mesh_renders(name, tmp_path):
    """`geodesia view MESH -s V` on each real mesh (heat field; display decimated above 200k faces)."""
    from matplotlib import image

    from conftest import shared_mesh_path
    from geodesia.cli import main

    path = shared_mesh_path(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gd.GeodesiaWarning)
        mesh = gd.load(path)
    v = int(np.flatnonzero(np.asarray(mesh.vertex_components) >= 0)[0])
    page = tmp_path / "view.html"
    assert main(["view", str(path), "-s", str(v), "--method", "heat", "-o", str(page)]) == 0
    png = tmp_path / "view.png"
    log = _screenshot(page, png, tmp_path)
    assert png.exists(), log[-2000:]
    errors = [line for line in log.splitlines() if "Uncaught" in line or ("CONSOLE" in line and "rror" in line)]
    assert not errors, errors
    img = image.imread(png)[..., :3]
    h, w = img.shape[:2]
    colours = np.unique((img[h // 4: 3 * h // 4, w // 4: 3 * w // 4].reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    assert len(colours) > 50, "the canvas looks blank"

