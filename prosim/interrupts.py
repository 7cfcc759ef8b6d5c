"""Ctrl-C (SIGINT) and SIGTERM stop a command at once, with status 130 or 143, leaving every
earlier file whole (files are written under temporary names: :mod:`prosim.files`).

A library in the middle of its work (VTK's renderer, say) may catch the KeyboardInterrupt
and go on; the signal is remembered, and :func:`check` (called between the stages of a run)
raises it again, so an interrupted run never ends as if it had finished.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

EXIT_STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}     # 128 + the signal's number
_received: list[int] = []


class Terminated(SystemExit):
    """SIGTERM arrived: leave, running the clean-ups on the way (status 143)."""


def _handle(signum, frame) -> None:
    _received.append(signum)
    _raise(signum)


def _raise(signum: int) -> None:
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise Terminated(EXIT_STATUS[signum])


def check() -> None:
    """Raise the interruption again if a signal came and was swallowed since the start."""
    if _received:
        _raise(_received[-1])


@contextmanager
def stopping_on_signals():
    """Within the block, SIGINT raises KeyboardInterrupt and SIGTERM :class:`Terminated`
    (outside the main thread, where handlers cannot be set, nothing changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received.clear()
    earlier = {s: signal.signal(s, _handle) for s in EXIT_STATUS}
    try:
        yield
    finally:
        for s, handler in earlier.items():
            signal.signal(s, handler)
