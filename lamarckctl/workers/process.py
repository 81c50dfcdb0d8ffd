"""The process back end: a local pool of worker processes, one per core by default.

Each worker is a fresh interpreter (the ``spawn`` start method: nothing of the driver's state,
threads or open store leaks into it) that holds BLAS and OpenMP to one thread, so n workers use
n cores and never oversubscribe them. Progress of running lifetimes comes back over a queue and
is handed to ``on_progress``.

Workers ignore Ctrl-C and SIGTERM (a terminal, ``scancel`` or ``timeout`` may send them to every
process of the job): the driver stops them. And they never outlive the driver, however it dies:
on Linux the kernel kills a worker when the driver does (``PR_SET_PDEATHSIG``); elsewhere a
watchdog thread in the worker exits when its parent process is gone. With the workers gone, the
multiprocessing resource tracker (which ends when the last process holding its pipe does) ends
too.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import os
import queue as queue_mod
import signal
import sys
import threading
import time
from collections.abc import Collection
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from lamarckctl.workers.base import ProgressSink, Workers
from lamarckctl.workers.tasks import LifetimeResult, LifetimeTask, ProgressEvent

__all__ = ["ProcessWorkers", "pin_threads", "die_with_parent"]

#: Environment variables that cap the thread pools of BLAS/OpenMP libraries.
_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")

# Set in each worker by the initializer: where progress events go.
_progress_queue: Any = None


def pin_threads() -> None:
    """Hold BLAS and OpenMP to one thread in this process.

    The variables cover libraries loaded from now on; ``threadpoolctl`` also caps those already
    loaded (numpy may be imported while the worker unpickles its first task).
    """
    for var in _THREAD_VARS:
        os.environ[var] = "1"
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1)


#: ``prctl`` option: the signal this process gets when its parent thread dies (linux/prctl.h).
_PR_SET_PDEATHSIG = 1
#: Seconds between two looks at the parent process, where ``prctl`` is not available.
_WATCH_PARENT_S = 0.5


def die_with_parent(parent_pid: int, use_prctl: bool = True) -> None:
    """End this process as soon as its parent (the driver, ``parent_pid``) is gone.

    On Linux the kernel sends SIGKILL when the thread that started this process ends (the
    driver's thread that submits lifetimes, which outlives its pool). Elsewhere, if ``prctl``
    fails, or without ``use_prctl``, a daemon thread polls the parent pid. A parent that died
    before this was armed is caught by the check that follows.
    """
    armed = False
    if use_prctl and sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    if os.getppid() != parent_pid:
        os._exit(1)
    if not armed:

        def watch() -> None:
            while os.getppid() == parent_pid:
                time.sleep(_WATCH_PARENT_S)
            os._exit(1)

        threading.Thread(target=watch, name="lamarckctl-watch-parent", daemon=True).start()


def _init_worker(progress_queue: Any, parent_pid: int) -> None:
    global _progress_queue
    die_with_parent(parent_pid)
    # The driver owns stopping: it stops the pool itself, without a traceback from every worker.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    pin_threads()
    _progress_queue = progress_queue


def _report(event: ProgressEvent) -> None:
    if _progress_queue is not None:
        with contextlib.suppress(Exception):  # progress is best effort, never a failure
            _progress_queue.put_nowait(event)


def _run_task(task: LifetimeTask) -> LifetimeResult:
    from lamarckctl.workers.lifetime import run_lifetime

    return run_lifetime(task, on_progress=_report)


class ProcessWorkers(Workers):
    """A :class:`~concurrent.futures.ProcessPoolExecutor` of spawned, single-threaded workers.

    Args:
        n_workers: worker processes; None = one per CPU core.
        on_progress: receives CMA-generation progress of running lifetimes.
    """

    name = "process"

    def __init__(self, n_workers: int | None = None, on_progress: ProgressSink | None = None):
        n = n_workers or os.cpu_count() or 1
        super().__init__(capacity=n, on_progress=on_progress)
        ctx = mp.get_context("spawn")
        self._queue = ctx.Queue()
        self._pool = ProcessPoolExecutor(
            max_workers=n,
            mp_context=ctx,
            initializer=_init_worker,
            initargs=(self._queue, os.getpid()),
        )

    def submit(self, task: LifetimeTask) -> Future[LifetimeResult]:
        return self._pool.submit(_run_task, task)

    def _drain(self) -> None:
        while True:
            try:
                event = self._queue.get_nowait()
            except (queue_mod.Empty, OSError, ValueError):
                return
            if self.on_progress is not None:
                self.on_progress(event)

    def completed(
        self, futures: Collection[Future[LifetimeResult]], timeout: float | None = None
    ) -> list[Future[LifetimeResult]]:
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            step = 0.25 if deadline is None else max(0.0, min(0.25, deadline - time.monotonic()))
            done, _ = wait(futures, timeout=step, return_when=FIRST_COMPLETED)
            self._drain()
            if done or not futures:
                return list(done)
            if deadline is not None and time.monotonic() >= deadline:
                return []

    def close(self, cancel: bool = False) -> None:
        if cancel:
            # Running lifetimes may take minutes: stop their processes rather than wait. SIGKILL,
            # since workers ignore SIGTERM (it is the driver's to act on).
            processes = list(getattr(self._pool, "_processes", {}).values())
            self._pool.shutdown(wait=False, cancel_futures=True)
            for proc in processes:
                with contextlib.suppress(Exception):
                    proc.kill()
            for proc in processes:
                with contextlib.suppress(Exception):
                    proc.join(timeout=5)
        else:
            self._pool.shutdown(wait=True)
        self._drain()
        self._queue.close()
        self._queue.join_thread()
