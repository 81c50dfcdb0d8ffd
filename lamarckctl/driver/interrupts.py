"""Ctrl-C that never lands inside a store commit.

While the driver is in a critical section (writing to the store), SIGINT only sets a flag; the
:class:`KeyboardInterrupt` is raised when the section ends. Elsewhere it is raised at once, so a
driver waiting on its workers stops immediately. SQLite would roll back a half-done transaction
anyway; deferring keeps the driver's own bookkeeping in step with what was committed.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

__all__ = ["Interrupts"]


class Interrupts:
    """Installs a SIGINT handler for the duration of a ``with`` block (main thread only)."""

    def __init__(self) -> None:
        self.requested = False
        self._depth = 0
        self._previous: Any = None
        self._installed = False

    def __enter__(self) -> Interrupts:
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handle)
            self._installed = True
        return self

    def __exit__(self, *_: object) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
            self._installed = False

    def _handle(self, _signum: int, _frame: FrameType | None) -> None:
        self.requested = True
        if self._depth == 0:
            raise KeyboardInterrupt

    @contextmanager
    def critical(self) -> Iterator[None]:
        """A section Ctrl-C must not interrupt; a pending Ctrl-C is raised when it ends."""
        self._depth += 1
        try:
            yield
        finally:
            self._depth -= 1
        if self._depth == 0 and self.requested:
            raise KeyboardInterrupt
