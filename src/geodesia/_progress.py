"""Progress bars for long multi-step work (pairwise rows, remeshing samples, CLI loops).

tqdm draws them when installed (``pip install 'geodesia[progress]'``); otherwise a plain one-line
counter is rewritten on stderr. Off unless asked for: the library never prints by itself.
"""

from __future__ import annotations

import sys
import time
from typing import Any


class _LineCounter:
    """A minimal stand-in for tqdm: ``desc: k/total (p%) t s`` rewritten in place on a stream."""

    def __init__(self, total: int, desc: str, stream: Any):
        self.total, self.desc, self.stream, self.n = int(total), desc, stream, 0
        self.start = self.drawn = time.perf_counter()
        self._draw()

    def _draw(self) -> None:
        pct = 100.0 * self.n / self.total if self.total else 100.0
        self.drawn = time.perf_counter()
        self.stream.write(f"\r{self.desc}: {self.n}/{self.total} ({pct:.0f}%) {self.drawn - self.start:.1f} s")
        self.stream.flush()

    def update(self, n: int = 1) -> None:
        self.n += n
        if time.perf_counter() - self.drawn >= 0.2:  # at most five redraws a second
            self._draw()

    def close(self) -> None:
        self._draw()
        self.stream.write("\n")
        self.stream.flush()


class _Silent:
    total = 0

    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


class progress_bar:
    """``with progress_bar(total, "rows", enabled) as bar: ... bar.update(k)``."""

    def __init__(self, total: int, desc: str, enabled: bool = True, stream: Any = None):
        self.total, self.desc, self.enabled = total, desc, bool(enabled)
        self.stream = stream if stream is not None else sys.stderr
        self.bar: Any = _Silent()

    def __enter__(self):
        if self.enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                self.bar = _LineCounter(self.total, self.desc, self.stream)
            else:
                self.bar = tqdm(total=self.total, desc=self.desc, file=self.stream, leave=True)
        return self.bar

    def __exit__(self, *exc: Any) -> None:
        self.bar.close()
