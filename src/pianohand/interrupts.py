"""SIGTERM, the signal of ``kill``, ``timeout`` and batch schedulers, handled as SIGINT is.

Python turns SIGINT into KeyboardInterrupt, and every command cleans up on it: staging
folders removed, workers stopped, rows kept for ``--resume``. SIGTERM's default ends the
process at once and leaves all that behind; inside :func:`terminate_as_interrupt` it raises
KeyboardInterrupt too, so the same cleanup runs.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")


@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt in the block (the handler before it back after);
    nothing changes off the main thread, where Python sets no handlers."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    before = signal.signal(signal.SIGTERM, _interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, before)
