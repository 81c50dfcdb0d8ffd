"""The inline back end: lifetimes run one at a time in the driver's own process.

For tests and debugging (a debugger or profiler sees the whole lifetime). Tasks run lazily, in
submission order, when the driver asks for completed work, so the driver's loop is the same as
with a pool; :func:`run_lifetime` holds BLAS to one thread, so results are bit-identical to the
process back end.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection
from concurrent.futures import Future

from lamarckctl.workers.base import ProgressSink, Workers
from lamarckctl.workers.lifetime import run_lifetime
from lamarckctl.workers.tasks import LifetimeResult, LifetimeTask

__all__ = ["InlineWorkers"]


class InlineWorkers(Workers):
    """Runs each lifetime in the calling process when :meth:`completed` is called."""

    name = "inline"

    def __init__(self, on_progress: ProgressSink | None = None) -> None:
        super().__init__(capacity=1, on_progress=on_progress)
        self._queue: deque[tuple[Future[LifetimeResult], LifetimeTask]] = deque()

    def submit(self, task: LifetimeTask) -> Future[LifetimeResult]:
        future: Future[LifetimeResult] = Future()
        self._queue.append((future, task))
        return future

    def completed(
        self, futures: Collection[Future[LifetimeResult]], timeout: float | None = None
    ) -> list[Future[LifetimeResult]]:
        done = [f for f in futures if f.done()]
        if done:
            return done
        wanted = set(futures)
        while self._queue:
            future, task = self._queue.popleft()
            if future.cancelled():
                continue
            self._run(future, task)
            if future in wanted:
                return [future]
        return []

    def _run(self, future: Future[LifetimeResult], task: LifetimeTask) -> None:
        if not future.set_running_or_notify_cancel():
            return
        try:
            future.set_result(run_lifetime(task, on_progress=self.on_progress))
        except BaseException as exc:
            # Ctrl-C during a lifetime: nothing is half done, the task is simply lost.
            future.set_exception(exc)
            if not isinstance(exc, Exception):
                raise

    def close(self, cancel: bool = False) -> None:
        while self._queue:
            future, task = self._queue.popleft()
            if cancel:
                future.cancel()
            else:
                self._run(future, task)
