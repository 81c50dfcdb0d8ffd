"""Where lifetimes run: one interface, several back ends (inline, a local process pool).

A lifetime is a pure task (:class:`LifetimeTask`: body, start state, settings, seed) and its
outcome pure data (:class:`LifetimeResult`); :func:`run_lifetime` computes one, wherever it runs.
A task with an :class:`Encoding` gets its final state back in the store's own encoding
(:mod:`lamarckctl.store.encoding`), so the driver only writes bytes.
Back ends implement :class:`Workers`; the results never depend on which back end or how many
workers (SPEC §11).
"""

from lamarckctl.workers.base import ProgressSink, Workers
from lamarckctl.workers.factory import BACKENDS, make_workers
from lamarckctl.workers.inline import InlineWorkers
from lamarckctl.workers.lifetime import default_start, run_lifetime
from lamarckctl.workers.process import ProcessWorkers, pin_threads
from lamarckctl.workers.tasks import (
    Encoding,
    LifetimeResult,
    LifetimeTask,
    ProgressEvent,
    TaskId,
)

__all__ = [
    "BACKENDS",
    "Encoding",
    "InlineWorkers",
    "LifetimeResult",
    "LifetimeTask",
    "ProcessWorkers",
    "ProgressEvent",
    "ProgressSink",
    "TaskId",
    "Workers",
    "default_start",
    "make_workers",
    "pin_threads",
    "run_lifetime",
]
