"""Ctrl-C deferred over a step that must not be cut short (a compiled module's start-up, a cluster's)."""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType


@contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT for the duration, then act on it as the process's handler would have.

    SIGINT is blocked on this thread (threads and child processes started meanwhile
    inherit the mask), and a SIGINT delivered to a thread that does not block it
    (one that NumPy's BLAS started earlier, say) is only recorded: Python runs its
    handler on the main thread wherever the step is, so the handler must not raise
    there. At the end the mask and the handler are restored and a SIGINT that
    arrived is raised again, for the restored handler (Ctrl-C's raises
    KeyboardInterrupt). Off the main thread, where no handler runs, nothing is held.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    arrived: list[int] = []

    def record(signum: int, frame: FrameType | None) -> None:
        arrived.append(signum)

    handler = signal.getsignal(signal.SIGINT)  # None: installed outside Python, left alone
    if handler is not None:
        signal.signal(signal.SIGINT, record)
    before = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)  # one held meanwhile is recorded now
        if handler is not None:
            signal.signal(signal.SIGINT, handler)
        if arrived:
            signal.raise_signal(signal.SIGINT)
