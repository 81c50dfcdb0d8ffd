"""Ctrl-C and SIGTERM that never land inside a store commit; a second one stops at once.

SIGTERM is what batch schedulers (SLURM's time limit, ``scancel``), ``timeout`` and ``kill``
send; it is treated exactly like Ctrl-C (SIGINT). While the driver is in a critical section
(writing to the store), the first signal only sets a flag; :class:`Stopped` (a
:class:`KeyboardInterrupt`) is raised when the section ends. Elsewhere it is raised at once, so a
driver waiting on its workers stops immediately and leaves its runs ``interrupted``. SQLite would
roll back a half-done transaction anyway; deferring keeps the driver's own bookkeeping in step
with what was committed.

The handler may run anywhere in the main thread, including inside a finalizer or weakref
callback (SQLAlchemy's connection pool has some) where Python swallows an exception and prints
"Exception ignored in ...". The signal is recorded before :class:`Stopped` is raised, so such a
swallowed stop is not lost: while the handlers are installed, the unraisable-exception hook
drops our own :class:`Stopped` quietly, and the driver calls :meth:`Interrupts.check` once per
round of its loop, which raises the pending stop there.

A second signal means "now": the handler is reset to the system's default and the signal sent
again, so the process ends by that signal on the spot (a shell sees 130 or 143). Its runs then
stay ``running`` with a dead driver, which ``resume`` takes over like a killed one; its workers
end with it (see :mod:`lamarckctl.workers.process`).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

__all__ = ["Interrupts", "Stopped", "SIGNALS", "signal_name"]

#: The signals that stop the driver gracefully.
SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM)


def signal_name(signum: int) -> str:
    """How messages name a stop signal: ``Ctrl-C`` for SIGINT, else ``SIGTERM`` and so on."""
    return "Ctrl-C" if signum == signal.SIGINT else signal.Signals(signum).name


class Stopped(KeyboardInterrupt):
    """The driver was asked to stop by a signal.

    Attributes:
        signum: the signal (SIGINT or SIGTERM); a command exits with ``128 + signum``.
    """

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(signal_name(signum))
        self.signum = int(signum)


class Interrupts:
    """Installs SIGINT and SIGTERM handlers for the duration of a ``with`` block.

    Only in the main thread (Python runs signal handlers there); elsewhere the block installs
    nothing and a signal keeps its usual effect.

    Attributes:
        signum: the first stop signal received, or None.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self._depth = 0
        self._previous: dict[int, Any] = {}
        self._previous_hook: Any = None

    @property
    def requested(self) -> bool:
        """Whether a stop signal has arrived."""
        return self.signum is not None

    def __enter__(self) -> Interrupts:
        if threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handle)
            self._previous_hook = sys.unraisablehook
            sys.unraisablehook = self._unraisable
        return self

    def __exit__(self, *_: object) -> None:
        for sig, previous in self._previous.items():
            signal.signal(sig, previous)
        self._previous = {}
        if self._previous_hook is not None:
            sys.unraisablehook = self._previous_hook
            self._previous_hook = None

    def _unraisable(self, unraisable: Any) -> None:
        """Drop a :class:`Stopped` swallowed by a finalizer (it is pending in ``signum``)."""
        if isinstance(unraisable.exc_value, Stopped) and self.signum is not None:
            return
        (self._previous_hook or sys.__unraisablehook__)(unraisable)

    def check(self) -> None:
        """Raise a pending stop now, unless inside a critical section (it is raised there)."""
        if self.signum is not None and self._depth == 0:
            raise Stopped(self.signum)

    def _handle(self, signum: int, _frame: FrameType | None) -> None:
        if self.signum is not None:
            # The second signal: stop now, by the signal itself (no cleanup, no commit).
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)
            return
        self.signum = signum
        if self._depth == 0:
            raise Stopped(signum)

    @contextmanager
    def critical(self) -> Iterator[None]:
        """A section a stop signal must not interrupt; a pending one is raised when it ends."""
        self._depth += 1
        try:
            yield
        finally:
            self._depth -= 1
        if self._depth == 0 and self.signum is not None:
            raise Stopped(self.signum)
