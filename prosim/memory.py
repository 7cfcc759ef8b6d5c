"""Memory figures of this process (Linux /proc): what it holds now, and its peak since a reset;
and :func:`in_fresh_process`, to measure a peak of its own.

Used by ``prosim run`` (memory per stage) and the benchmarks. Elsewhere the figures are None.
"""
from __future__ import annotations

import multiprocessing
import os

from .errors import MemoryShortError


def _status(field: str) -> int | None:
    """A memory figure from /proc/self/status in bytes, or None where there is none."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def resident() -> int | None:
    """Bytes of memory this process holds now."""
    return _status("VmRSS")


def peak() -> int | None:
    """The most bytes this process has held since :func:`reset_peak` (or since it started)."""
    return _status("VmHWM")


def reset_peak() -> int | None:
    """Set the peak to what the process holds now (Linux: clear_refs 5), and return that;
    so that an earlier peak (imports that rose and fell) does not hide the next one."""
    try:
        with open("/proc/self/clear_refs", "w") as refs:
            refs.write("5")
    except OSError:
        return None
    return resident()


def measured(work):
    """``work()``, timed: (its result, seconds, bytes it added to this process's memory
    peak, or None where there are no such figures)."""
    import time

    before = reset_peak()
    start = time.perf_counter()
    result = work()
    seconds = time.perf_counter() - start
    top = peak()
    return result, seconds, None if top is None or before is None else top - before


def available() -> int:
    """Bytes the machine can hand out now without swapping (psutil's ``available``)."""
    import psutil
    return int(psutil.virtual_memory().available)


def check_room(nbytes: int, what: str, instead: str, free_bytes: int | None = None) -> None:
    """Before allocating ``nbytes`` for ``what``: a ResourceWarning when that is more than
    80 % of the memory available now (it may still fit once other programs let go, or in
    swap, slowly), and a MemoryShortError (with the figures and ``instead``) when it is more
    than the machine's memory and swap together, where it cannot succeed and the system would
    kill the process midway."""
    import warnings

    import psutil

    free_bytes = available() if free_bytes is None else free_bytes
    ceiling = psutil.virtual_memory().total + psutil.swap_memory().total
    figures = (f"{what} needs {nbytes / 2 ** 30:.2f} GiB; {free_bytes / 2 ** 30:.2f} GiB is "
               f"available now, of {ceiling / 2 ** 30:.1f} GiB memory and swap")
    if nbytes > ceiling:
        raise MemoryShortError(f"{figures}. {instead}")
    if nbytes > 0.8 * free_bytes:
        warnings.warn(f"{figures}: it may not fit. {instead}", ResourceWarning, stacklevel=3)


def in_fresh_process(target, *args):
    """``target(*args)`` in a fresh process, so that its memory peak is its own; returns what
    the target returns. Its C allocator hands every large block back to the system when it is
    freed (a fixed mmap threshold of 4 MiB: n x n matrices above it, the (n, 3) temporaries
    of a step below), so the peak is live memory."""
    os.environ.setdefault("MALLOC_MMAP_THRESHOLD_", str(1 << 22))
    pool = multiprocessing.get_context("spawn").Pool(1)
    try:
        return pool.apply(target, args)
    finally:
        pool.close()     # and join: leaving it to terminate() leaks its semaphores
        pool.join()
