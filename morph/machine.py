"""What the machine offers this process: cores and memory (used to size threads, workers and
caches)."""

from __future__ import annotations

import contextlib
import functools
import os

from .errors import ResourceError

__all__ = ["available_cores", "physical_memory", "check_memory", "MEMORY_SHARE", "format_bytes",
           "blas_threads", "FRAME_BLAS_THREADS"]

#: BLAS threads for the frame products. One: the products (N x 13 by 13 x 3F, or a blend's
#: F x K by K x 3N) are memory-bound, and two morph processes side by side (--jobs, Dask
#: workers, a user's batch script) each with OpenBLAS's thread per core took 2.1x as long as
#: one alone; with one thread each, 1.06x (benchmarks/RESULTS.md, "Threads").
FRAME_BLAS_THREADS = 1

#: Work estimated to need more than this share of the physical memory is refused up front.
MEMORY_SHARE = 0.5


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


def format_bytes(n: float) -> str:
    """A byte count for people: "3.2 GB"."""
    for unit in ("bytes", "KB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n:.1f} TB"  # pragma: no cover


def check_memory(nbytes: float, what: str, hint: str) -> None:
    """Raise :class:`~morph.errors.ResourceError` if ``nbytes`` exceed MEMORY_SHARE of the
    physical memory, naming the estimate.

    Parameters
    ----------
    nbytes : float
        Estimated peak memory of the work.
    what : str
        The work, e.g. "all pairwise distances of 20,000 shapes".
    hint : str
        What to do instead.
    """
    limit = MEMORY_SHARE * physical_memory()
    if nbytes > limit:
        raise ResourceError(f"{what} would need about {format_bytes(nbytes)} of memory, more "
                            f"than {MEMORY_SHARE:.0%} of this machine's "
                            f"{format_bytes(physical_memory())}; {hint}")


@functools.cache
def _thread_pools():
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@contextlib.contextmanager
def blas_threads(n: int = FRAME_BLAS_THREADS):
    """Limit the BLAS libraries' threads to ``n`` inside the block (threadpoolctl; about 30 us
    to enter and leave), and restore them after.

    Parameters
    ----------
    n : int, default: FRAME_BLAS_THREADS
    """
    with _thread_pools().limit(limits=n, user_api="blas"):
        yield
