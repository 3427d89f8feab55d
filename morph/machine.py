"""What the machine offers this process: cores and memory (used to size threads, workers and
caches)."""

from __future__ import annotations

import os

__all__ = ["available_cores", "physical_memory"]


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity, else the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def physical_memory() -> int:
    """Bytes of physical memory (a huge number where it cannot be told)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return 2**62
