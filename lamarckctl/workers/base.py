"""The one interface every back end implements: submit lifetimes, collect finished ones.

The driver only ever calls :meth:`Workers.submit`, :meth:`Workers.completed` and
:meth:`Workers.close`, with :class:`~lamarckctl.workers.tasks.LifetimeTask` values in and
:class:`~lamarckctl.workers.tasks.LifetimeResult` values out (through
:class:`concurrent.futures.Future`). A back end decides where the lifetime function runs, never
what it computes: each task carries its own seed, so results are the same on every back end and
for any number of workers (SPEC §11). A cluster back end (Dask's futures) fits the same shape:
wrap its futures, or adapt them in :meth:`completed`.
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Collection
from concurrent.futures import Future

from lamarckctl.workers.tasks import LifetimeResult, LifetimeTask, ProgressEvent

__all__ = ["Workers", "ProgressSink"]

#: Receives CMA-generation progress of running lifetimes (display only; may be dropped).
ProgressSink = Callable[[ProgressEvent], None]


class Workers(abc.ABC):
    """Where lifetimes run.

    Attributes:
        name: the back end's name (``inline``, ``process``, ...).
        capacity: how many lifetimes run at once; the driver keeps about this many in flight
            (plus a few queued, so a worker never waits for the driver).
    """

    name: str = "abstract"

    def __init__(self, capacity: int, on_progress: ProgressSink | None = None) -> None:
        if capacity < 1:
            raise ValueError(f"capacity must be at least 1, got {capacity}")
        self._capacity = capacity
        self.on_progress = on_progress

    @property
    def capacity(self) -> int:
        """How many lifetimes run at once (a back end may follow a cluster that grows)."""
        return self._capacity

    @abc.abstractmethod
    def submit(self, task: LifetimeTask) -> Future[LifetimeResult]:
        """Queue one lifetime; the future resolves to its result."""

    @abc.abstractmethod
    def completed(
        self, futures: Collection[Future[LifetimeResult]], timeout: float | None = None
    ) -> list[Future[LifetimeResult]]:
        """The futures among ``futures`` that are done, waiting up to ``timeout`` seconds.

        Returns at least one done future unless ``timeout`` passes first (then possibly none).
        Progress events that arrive meanwhile go to ``on_progress``.
        """

    @abc.abstractmethod
    def close(self, cancel: bool = False) -> None:
        """Release the workers; with ``cancel``, drop queued and running lifetimes at once."""

    def __enter__(self) -> Workers:
        return self

    def __exit__(self, exc_type: object, *_: object) -> None:
        # Leaving on an exception (Ctrl-C, a store error) must not wait for running lifetimes.
        self.close(cancel=exc_type is not None)
