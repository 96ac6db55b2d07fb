"""Hypothesis fuzzing of every public entry point in a subprocess (`fuzz_worker.py`), so that a
crash cannot hide: the short run is part of the suite; `python -m pytest -m fuzz tests/invalid`
runs the long seeded one."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

WORKER = Path(__file__).with_name("fuzz_worker.py")


def _run(examples: int, seed: int, timeout: float) -> None:
    proc = subprocess.run([sys.executable, str(WORKER), "--examples", str(examples), "--seed", str(seed)],
                          capture_output=True, text=True, timeout=timeout)
    lines = proc.stdout.splitlines()
    last = next((line for line in reversed(lines) if line.startswith("EXAMPLE")), "(none)")
    failures = [line for line in lines if line.startswith("FAILURE")]
    assert proc.returncode == 0, (f"exit {proc.returncode}; last example: {last}\n" + "\n".join(failures)
                                  + "\n" + proc.stderr[-3000:])


@pytest.mark.parametrize("seed", [0, 1])
def test_entry_points_short(seed):
    _run(120, seed, timeout=600)


@pytest.mark.fuzz
@pytest.mark.parametrize("seed", range(5))
def test_entry_points_long(seed):
    _run(2000, 100 + seed, timeout=3600)
