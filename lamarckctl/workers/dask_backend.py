"""The Dask back end: lifetimes on a ``dask.distributed`` cluster (extra ``lamarckctl[dask]``).

``--cluster tcp://HOST:8786`` connects to a running scheduler (a SLURM allocation, a lab
server); ``--cluster local:N`` starts a :class:`~distributed.LocalCluster` of N single-threaded
worker processes on this machine (``local:NxT``: T lifetimes in flight in each, as a GPU worker
serves several lifetimes on its one device, docs/gpu.md); ``--cluster slurm:N`` starts a
scheduler here and N worker jobs on SLURM (:mod:`lamarckctl.workers.slurm`); ``--cluster
PATH.json`` reads the address from a scheduler file (``dask scheduler --scheduler-file``).
Workers need lamarckctl, the same version, and nothing else: a task carries its body, start
state, settings and seed, and a result is plain data. The store never leaves the driver.

Faults: a worker that dies mid-lifetime is noticed by the scheduler, which runs the task again
elsewhere (``distributed.scheduler.allowed-failures``); should the scheduler give up
(:class:`~distributed.KilledWorker`), the task is submitted again a few more times from here.
Lifetimes are pure functions of their task, so a rerun gives the same result. A scheduler that
disappears cancels every future; :meth:`DaskWorkers.completed` then raises
:class:`~lamarckctl.errors.WorkersError` and the driver stops with the runs resumable.

This module imports ``distributed``; nothing in the default install imports it (the factory
imports it only for ``--cluster``).
"""

from __future__ import annotations

import contextlib
import logging
import os
import queue as queue_mod
import time
import uuid
import warnings
from collections.abc import Collection
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any, Literal

import dask
import distributed
import numpy as np
from dask.utils import parse_timedelta
from distributed import Client, LocalCluster
from distributed.diagnostics.plugin import WorkerPlugin

from lamarckctl import __version__
from lamarckctl.bounds import MAX_WORKERS
from lamarckctl.errors import ConfigError, WorkersError
from lamarckctl.evolve.selection import Key
from lamarckctl.workers.base import ProgressSink, Workers
from lamarckctl.workers.tasks import LifetimeResult, LifetimeTask, ProgressEvent

__all__ = ["ClusterSpec", "DaskWorkers", "PinThreadsPlugin", "parse_cluster"]

#: Worker environment of a local cluster: BLAS and OpenMP hold one thread from the start.
_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
_PLUGIN_NAME = "lamarckctl-pin-threads"
# Why a dask future stopped without a result, as the driver's message says it.
_LOST = "lost the connection to the Dask scheduler"

#: The Dask worker resource a warp lifetime asks one slot of, where workers offer it.
GPU_RESOURCE = "GPU"
# Seconds between two readings of the cluster's size.
_THREADS_EVERY_S = 5.0

_Pending = tuple[Future[LifetimeResult], LifetimeTask, int, "distributed.Future"]


@dataclass(frozen=True)
class ClusterSpec:
    """Where the Dask workers are, parsed from ``--cluster``.

    Attributes:
        kind: ``local`` (start a LocalCluster), ``slurm`` (start a scheduler here and worker
            jobs on SLURM), ``address`` (connect to a running scheduler) or ``file`` (a scheduler
            file written by ``dask scheduler --scheduler-file``).
        n_workers: worker processes of a local cluster, worker jobs of a SLURM one; None
            otherwise.
        target: the scheduler address or the scheduler file path; None for a local cluster.
        threads: lifetimes in flight per worker process of a local cluster (``local:NxT``):
            several lifetimes sharing one process, and its warp device.
    """

    kind: Literal["local", "slurm", "address", "file"]
    n_workers: int | None = None
    target: str | None = None
    threads: int = 1

    def __str__(self) -> str:
        if self.kind in ("local", "slurm"):
            per = f"x{self.threads}" if self.threads > 1 else ""
            return f"{self.kind}:{self.n_workers}{per}"
        return str(self.target)


def parse_cluster(text: str) -> ClusterSpec:
    """Parse ``--cluster``: ``local:N[xT]``, ``slurm:N``, ``PROTOCOL://HOST:PORT`` or ``PATH.json``.

    Raises:
        ConfigError: anything else, or a local or SLURM cluster of fewer than one worker.
    """
    value = text.strip()
    threads = 1
    if value.startswith("local:") and "x" in value:
        value, _, per = value.partition("x")
        if not (per.isascii() and per.isdigit() and len(per) <= 4 and 1 <= int(per) <= 256):
            raise ConfigError(
                f"--cluster: local:NxT needs a thread count T of 1..256 per worker, "
                f"got {text[:40]!r}"
            )
        threads = int(per)
    for kind, what in (("local", "worker"), ("slurm", "job")):
        if value.startswith(f"{kind}:"):
            count = value.removeprefix(f"{kind}:")
            if not (count.isascii() and count.isdigit() and len(count) <= 6) or not (
                1 <= int(count) <= MAX_WORKERS
            ):
                raise ConfigError(
                    f"--cluster: {kind}:N needs a {what} count N of 1..{MAX_WORKERS}, "
                    f"got {text[:40]!r}"
                )
            return ClusterSpec(kind, n_workers=int(count), threads=threads)  # type: ignore[arg-type]
    if "://" in value and value.split("://", 1)[1]:
        return ClusterSpec("address", target=value)
    if value.endswith(".json"):
        return ClusterSpec("file", target=value)
    raise ConfigError(
        f"--cluster: expected local:N (or local:NxT), slurm:N, a scheduler address like "
        f"tcp://HOST:8786 or a scheduler file ending in .json, got {text!r}"
    )


class PinThreadsPlugin(WorkerPlugin):
    """Holds BLAS and OpenMP to one thread in every worker and checks its lamarckctl version.

    Registered on the cluster when the driver connects; the scheduler also runs it on workers
    that join later. A worker with another lamarckctl version could compute different results,
    so it refuses to set up and the driver stops with a clear message.
    """

    idempotent = False  # a newer driver's plugin replaces an older one

    def __init__(self, version: str) -> None:
        self.version = version

    def setup(self, worker: Any) -> None:
        from lamarckctl.workers.process import pin_threads

        _check_version(self.version, worker.address)
        pin_threads()


def _check_version(driver_version: str, where: str) -> None:
    if __version__ != driver_version:
        raise RuntimeError(
            f"worker {where} runs lamarckctl {__version__}, the driver {driver_version}: "
            f"install the same version on every worker"
        )


def _run_task(task: LifetimeTask, topic: str | None, driver_version: str) -> LifetimeResult:
    """Run one lifetime on a worker, sending CMA progress to the driver under ``topic``."""
    from threadpoolctl import threadpool_limits

    from lamarckctl.workers.lifetime import run_lifetime

    worker = None
    with contextlib.suppress(ValueError):  # not on a worker (a direct call)
        worker = distributed.get_worker()
    # Again here: a worker that joined after a failed plugin setup would still take tasks.
    _check_version(driver_version, worker.address if worker is not None else "here")

    def report(event: ProgressEvent) -> None:
        if worker is None or topic is None:
            return
        msg = [event.run_id, event.key.generation, event.key.slot, event.generation,
               event.total, float(event.best)]  # fmt: skip
        with contextlib.suppress(Exception):  # progress is best effort, never a failure
            worker.log_event(topic, msg)

    # OpenMP's limit is per thread: hold it in the task's own thread too, so the arithmetic is
    # the same as in the process and inline back ends.
    with threadpool_limits(limits=1):
        return run_lifetime(task, on_progress=report)


class DaskWorkers(Workers):
    """Lifetimes as Dask futures on a local or remote cluster.

    Args:
        cluster: the ``--cluster`` value (see :func:`parse_cluster`), or a parsed spec.
        on_progress: receives CMA-generation progress of running lifetimes.
        connect_timeout_s: how long to wait for the scheduler (and, for a local cluster, for its
            workers to start); None = Dask's ``distributed.comm.timeouts.connect`` (30 s).
        max_resubmits: how often a task the scheduler gave up on (its workers kept dying) is
            submitted again before the run stops.

    Raises:
        ConfigError: a malformed ``--cluster`` value.
        WorkersError: no scheduler answered at the address, or a worker refused to set up.
    """

    name = "dask"

    def __init__(
        self,
        cluster: str | ClusterSpec,
        on_progress: ProgressSink | None = None,
        connect_timeout_s: float | None = None,
        max_resubmits: int = 2,
    ) -> None:
        self.spec = cluster if isinstance(cluster, ClusterSpec) else parse_cluster(cluster)
        self.max_resubmits = max_resubmits
        self._cluster: Any = None  # a LocalCluster or SLURMCluster started here
        self._keeper: Any = None  # keeps a SLURM cluster at its job count
        if connect_timeout_s is None:
            connect_timeout_s = float(
                parse_timedelta(dask.config.get("distributed.comm.timeouts.connect"))
            )
        self._client = self._connect(connect_timeout_s)
        # Our own topic, so drivers sharing a cluster never see each other's progress.
        self._topic = f"lamarckctl-progress-{self._client.id}"
        self._events: queue_mod.SimpleQueue[Any] = queue_mod.SimpleQueue()
        self._done: queue_mod.SimpleQueue[distributed.Future] = queue_mod.SimpleQueue()
        # dask key -> (our future, the task, attempts so far, the dask future). Holding the dask
        # future matters: the client releases (cancels) a task once nothing references it.
        self._pending: dict[str, _Pending] = {}
        self._closed = False
        self._lost: str | None = None  # why the scheduler is gone, once it is
        self._threads = (0, -np.inf)  # (threads last seen, when)
        self._gpu = (False, -np.inf)  # (some worker offers GPU slots, when seen)
        # Always listen: the driver may set ``on_progress`` after construction.
        self._client.subscribe_topic(self._topic, self._events.put)
        super().__init__(capacity=1, on_progress=on_progress)

    # -- connection -------------------------------------------------------------------------
    def _connect(self, timeout_s: float) -> Client:
        spec = self.spec
        try:
            if spec.kind == "local":
                assert spec.n_workers is not None
                # The scheduler and nannies of a local cluster live in this process: keep their
                # INFO chatter off the progress display (warnings, e.g. a restarted worker, stay).
                quiet = logging.getLogger("distributed")
                quiet.setLevel(max(quiet.getEffectiveLevel(), logging.WARNING))
                self._cluster = LocalCluster(
                    n_workers=spec.n_workers,
                    threads_per_worker=spec.threads,
                    processes=True,
                    # Any free port: the scheduler serves HTTP (health, and the dashboard when
                    # bokeh is installed) even without a dashboard, by default on 8787.
                    dashboard_address=":0",
                    silence_logs=logging.ERROR,
                    env=_THREAD_ENV,
                )
                client = Client(self._cluster, timeout=timeout_s)
                client.wait_for_workers(spec.n_workers, timeout=timeout_s)
            elif spec.kind == "slurm":
                from lamarckctl.workers.slurm import JobKeeper, start_slurm_cluster

                assert spec.n_workers is not None
                # Jobs may wait in SLURM's queue for long: no waiting for workers here; the
                # capacity follows the workers as they join.
                self._cluster = start_slurm_cluster(spec.n_workers)
                self._keeper = JobKeeper(self._cluster, spec.n_workers)
                client = Client(self._cluster, timeout=timeout_s)
            elif spec.kind == "file":
                if not os.path.exists(str(spec.target)):
                    raise ConfigError(
                        f"--cluster: scheduler file {spec.target} does not exist; start "
                        f"`dask scheduler --scheduler-file {spec.target}` first"
                    )
                client = Client(scheduler_file=spec.target, timeout=timeout_s)
            else:
                client = Client(spec.target, timeout=timeout_s)
        except (OSError, TimeoutError) as exc:
            self._close_cluster()
            raise WorkersError(
                f"--cluster: no Dask scheduler answered at {spec} within {timeout_s:g} s "
                f"({type(exc).__name__}); start it or check the address"
            ) from None
        try:
            client.register_plugin(PinThreadsPlugin(__version__), name=_PLUGIN_NAME)
        except Exception as exc:
            client.close()
            self._close_cluster()
            raise WorkersError(f"--cluster: a Dask worker could not set up: {exc}") from None
        return client

    def _close_cluster(self) -> None:
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close()
            self._cluster = None

    @property
    def client(self) -> Client:
        """The Dask client (for tests and benchmarks; the driver never needs it)."""
        return self._client

    def n_threads(self) -> int:
        """Worker threads the scheduler knows of now (0 while no worker has joined)."""
        return int(sum(self._client.nthreads().values()))

    @property
    def capacity(self) -> int:
        """Lifetimes that run at once: the cluster's worker threads, at least 1.

        Read from the scheduler at most every few seconds, so the driver keeps a cluster that
        grows (workers joining from queued SLURM jobs) busy too.
        """
        if self._keeper is not None:
            self._keeper.check()
        threads, when = self._threads
        now = time.monotonic()
        if now - when >= _THREADS_EVERY_S and self._client.status == "running":
            with contextlib.suppress(Exception):  # keep the last value while it cannot be read
                threads = self.n_threads()
            self._threads = (threads, now)
        return max(1, threads)

    def _resources(self, task: LifetimeTask) -> dict[str, float] | None:
        """What a lifetime asks of its worker: one ``GPU`` slot for a warp lifetime.

        Only when some worker of the cluster offers ``GPU`` slots (``dask worker --resources
        GPU=8``, docs/gpu.md): warp lifetimes then run on GPU workers alone, the C engine's
        anywhere, so one cluster mixes both. Without GPU workers nothing is asked (the warp
        engine then runs on whatever device each worker has; its fingerprint tells).
        """
        if task.episode.physics != "warp":
            return None
        now = time.monotonic()
        known, when = self._gpu
        if now - when > _THREADS_EVERY_S:
            with contextlib.suppress(Exception):
                workers = self._client.scheduler_info()["workers"].values()
                known = any(w.get("resources", {}).get(GPU_RESOURCE) for w in workers)
            self._gpu = (known, now)
        return {GPU_RESOURCE: 1} if known else None

    # -- the Workers interface -------------------------------------------------------------
    def submit(self, task: LifetimeTask) -> Future[LifetimeResult]:
        if self._closed:
            raise RuntimeError("submit on closed DaskWorkers")
        future: Future[LifetimeResult] = Future()
        self._send(future, task, attempt=0)
        return future

    def _send(self, future: Future[LifetimeResult], task: LifetimeTask, attempt: int) -> None:
        # A readable key for the dashboard; the random suffix keeps keys unique across drivers.
        key = f"lifetime-r{task.run_id}-{task.key}-{uuid.uuid4().hex[:12]}"
        with warnings.catch_warnings():
            # An inherited start state is big (C is n x n: 38 MB at n = 2172) and travels in the
            # task on purpose: the scheduler can then rerun it anywhere if its worker dies.
            warnings.filterwarnings("ignore", message="Sending large graph", category=UserWarning)
            dask_future = self._client.submit(
                _run_task,
                task,
                self._topic,
                __version__,
                key=key,
                pure=False,
                resources=self._resources(task),
            )
        self._pending[key] = (future, task, attempt, dask_future)
        dask_future.add_done_callback(self._done.put)

    def completed(
        self, futures: Collection[Future[LifetimeResult]], timeout: float | None = None
    ) -> list[Future[LifetimeResult]]:
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            self._settle(block_s=0.0)
            self._drain_events()
            self._check_connection()
            done = [f for f in futures if f.done()]
            if done or not futures:
                return done
            step = 0.25 if deadline is None else min(0.25, deadline - time.monotonic())
            if step <= 0:
                return []
            self._settle(block_s=step)

    def _settle(self, block_s: float) -> None:
        """Turn finished Dask futures into results, waiting up to ``block_s`` for the first."""
        try:
            first = self._done.get(timeout=block_s) if block_s > 0 else self._done.get_nowait()
        except queue_mod.Empty:
            return
        batch = [first]
        with contextlib.suppress(queue_mod.Empty):
            while True:
                batch.append(self._done.get_nowait())
        for dask_future in batch:
            self._settle_one(dask_future)

    def _check_connection(self) -> None:
        """Raise once the scheduler is known to be gone (every later call raises too)."""
        if self._lost is None and self._client.status in ("closing", "closed"):
            self._lost = f"{_LOST} at {self.spec}"
        if self._lost is not None:
            raise WorkersError(
                f"{self._lost}; the runs stay resumable: start the cluster again and run "
                f"`lamarckctl resume`"
            )

    def _settle_one(self, dask_future: distributed.Future) -> None:
        entry = self._pending.pop(str(dask_future.key), None)
        if entry is None:
            return
        future, task, attempt, _ = entry
        if future.cancelled():
            return
        status = dask_future.status
        if status == "cancelled":
            # Only the client cancels our futures, and only when the scheduler is gone.
            self._lost = f"{_LOST} at {self.spec}"
            self._pending[str(dask_future.key)] = entry  # cancelled with the rest at close
            return
        if status == "finished":
            try:
                result = dask_future.result()
            except (OSError, distributed.client.FutureCancelledError):
                self._lost = f"{_LOST} at {self.spec} while fetching a result"
                self._pending[str(dask_future.key)] = entry
                return
            future.set_result(result)
            return
        exc = dask_future.exception()
        if isinstance(exc, distributed.KilledWorker) and attempt < self.max_resubmits:
            # Workers kept dying under this task (preempted nodes, out of memory): try again.
            self._send(future, task, attempt + 1)
            return
        if isinstance(exc, distributed.KilledWorker):
            exc = WorkersError(
                f"lifetime {task.key} of run {task.run_id} killed {attempt + 1} rounds of Dask "
                f"workers; check the workers' memory and logs, then `lamarckctl resume`"
            )
        future.set_exception(exc if exc is not None else WorkersError("a Dask task failed"))

    def _drain_events(self) -> None:
        while True:
            try:
                _, msg = self._events.get_nowait()
            except queue_mod.Empty:
                return
            if self.on_progress is None:
                continue
            run_id, gen, slot, cma_gen, total, best = msg
            self.on_progress(ProgressEvent(run_id, Key(gen, slot), cma_gen, total, best))

    def close(self, cancel: bool = False) -> None:
        if self._closed:
            return
        self._closed = True
        if cancel or self._lost is not None:
            for future, _, _, dask_future in self._pending.values():
                future.cancel()
                with contextlib.suppress(Exception):
                    dask_future.cancel()
        else:
            # Finish what was submitted, as the process pool does on a clean close.
            with contextlib.suppress(WorkersError):
                while self._pending:
                    self.completed([entry[0] for entry in self._pending.values()])
        self._pending.clear()
        with contextlib.suppress(Exception):
            self._client.close(timeout=10)
        self._close_cluster()
