"""Every script in examples/ runs to completion (each in its own process)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.name for s in SCRIPTS])
def test_example_runs(script, tmp_path):
    proc = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip()
    # The docs page of its family shows the picture it writes: check it is a drawn picture.
    from test_docs import DOCS, PAGES

    page = next((p for p, s in PAGES.items() if s == script.name), None)
    if page is None:
        return
    pytest.importorskip("matplotlib")
    import numpy as np
    from matplotlib import image as mpimg

    image = re.findall(r"!\[[^\]]+\]\(images/([^)]+)\)", (DOCS / page).read_text())[0]
    written = tmp_path / image
    assert written.is_file() and written.stat().st_size > 10_000, f"{script.name} did not write {image}"
    pixels = mpimg.imread(written)[..., :3].reshape(-1, 3)
    assert len(np.unique((pixels * 255).astype(int), axis=0)) > 50  # drawn, not a blank page
