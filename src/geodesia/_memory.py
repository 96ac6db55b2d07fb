"""Fail fast, with an estimate, when a result would not fit in memory (instead of swapping)."""

from __future__ import annotations

import os

from .errors import InputError


def available_bytes() -> int:
    """Memory the OS can give now (Linux MemAvailable; else physical memory; else unlimited)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return 1 << 62


def require_memory(nbytes: float, where: str, what: str, hint: str = "") -> None:
    """Raise `InputError` when ``nbytes`` exceed 80 % of the available memory."""
    have = available_bytes()
    if nbytes > 0.8 * have:
        raise InputError(f"{where}: {what} needs about {nbytes / 2**30:.1f} GiB but only {have / 2**30:.1f} GiB "
                         f"is available{'; ' + hint if hint else ''}")
