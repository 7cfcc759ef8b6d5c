"""Memory figures of this process (Linux /proc): what it holds now, and its peak since a reset.

Used by ``prosim run`` (memory per stage) and the benchmarks. Elsewhere the figures are None.
"""
from __future__ import annotations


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
