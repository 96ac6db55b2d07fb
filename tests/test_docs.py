"""The docs pages: one per method family, each showing the picture its example script writes
(`tests/test_examples_scripts.py` runs the scripts and checks the pictures)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = {"distances.md": "distances.py", "paths.md": "paths.py", "grids.md": "grid_vessels.py",
         "applications.md": "remesh.py", "scale.md": "scale.py", "viz-cli.md": None}


def test_every_page_exists_is_indexed_and_its_images_exist():
    index = (DOCS / "README.md").read_text()
    for page in PAGES:
        text = (DOCS / page).read_text()
        assert f"({page})" in index
        images = re.findall(r"!\[[^\]]+\]\(([^)]+)\)", text)
        assert images, f"{page} shows no picture"
        for image in images:
            assert (DOCS / image).is_file(), f"{page}: {image} is missing"
