"""Dask workers as SLURM jobs, for ``--cluster slurm:N`` (extra ``lamarckctl[slurm]``).

The driver starts a Dask scheduler in its own process and submits N worker jobs through
dask-jobqueue's :class:`~dask_jobqueue.SLURMCluster`. What a job asks SLURM for comes from
Dask's configuration, key ``jobqueue.slurm`` (``~/.config/dask/jobqueue.yaml`` or
``DASK_JOBQUEUE__SLURM__*`` variables: ``queue``, ``account``, ``walltime``, ``cores``,
``memory``, ``job-extra-directives``, ``job-script-prologue``, ``interface``, ...), with
lamarckctl's defaults where it sets none: one core and 2 GB per job. Every job runs one worker
process of one thread per core.

Worker jobs belong to their driver: the driver cancels them when it stops (``scancel``), and a
worker whose scheduler is gone exits on its own after ``jobqueue.slurm.death-timeout`` (60 s)
should the driver be killed outright. A job that ends early (cancelled, preempted, out of time)
is submitted again, so the cluster keeps N jobs queued or running; the lifetimes it was running
rerun elsewhere with the same result.

This module imports ``dask_jobqueue``; only ``--cluster slurm:N`` imports this module.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from typing import Any

import dask

from lamarckctl.errors import ConfigError, WorkersError
from lamarckctl.wording import count

__all__ = ["JobKeeper", "start_slurm_cluster"]

#: The job name when the configuration keeps dask-jobqueue's own (``squeue -n lamarck-worker``).
JOB_NAME = "lamarck-worker"
#: Memory per core of a worker job when the configuration sets none.
MEMORY_PER_CORE_GB = 2
# Seconds between two checks that every job is still queued or running.
_KEEP_EVERY_S = 5.0


def start_slurm_cluster(n_jobs: int) -> Any:  # -> dask_jobqueue.SLURMCluster
    """Start a scheduler here and submit ``n_jobs`` worker jobs to SLURM.

    Raises:
        ConfigError: dask-jobqueue is not installed, or ``sbatch`` could not be run.
        WorkersError: SLURM refused the job (``sbatch``'s message is in the error).
    """
    # Importing dask_jobqueue replaces the process's SIGINT handler with ``sys.exit``
    # (dask_jobqueue/runner.py); keep the driver's own, so Ctrl-C still stops a run cleanly.
    previous = signal.getsignal(signal.SIGINT)
    try:
        from dask_jobqueue import SLURMCluster
    except ImportError as exc:
        raise ConfigError(
            f"--cluster slurm:N needs dask-jobqueue ({exc}): pip install 'lamarckctl[slurm]'"
        ) from None
    finally:
        if threading.current_thread() is threading.main_thread() and previous is not None:
            signal.signal(signal.SIGINT, previous)
    conf = dask.config.get("jobqueue.slurm", default={}) or {}
    cores = int(conf.get("cores") or 1)
    kwargs: dict[str, Any] = {
        "cores": cores,
        "processes": cores,  # one single-threaded worker process per core
        "memory": conf.get("memory") or f"{MEMORY_PER_CORE_GB * cores}GB",
    }
    if conf.get("name") in (None, "dask-worker"):
        kwargs["job_name"] = JOB_NAME
    try:
        cluster = SLURMCluster(**kwargs)
    except FileNotFoundError as exc:
        raise ConfigError(f"--cluster slurm:N: SLURM's commands are not here ({exc})") from None
    try:
        cluster.scale(jobs=n_jobs)
        _wait_submitted(cluster, n_jobs)
    except Exception as exc:
        with contextlib.suppress(Exception):
            cluster.close()
        raise WorkersError(
            f"--cluster slurm:{n_jobs}: could not submit the worker jobs: {exc}"
        ) from None
    return cluster


def _wait_submitted(cluster: Any, n_jobs: int, timeout_s: float = 60.0) -> None:
    """Wait until sbatch has accepted every job (it raises in the cluster's loop otherwise)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        ids = [getattr(job, "job_id", None) for job in cluster.workers.values()]
        if len(ids) >= n_jobs and all(ids):
            return
        time.sleep(0.1)
    raise TimeoutError(f"sbatch did not accept {count(n_jobs, 'job')} within {timeout_s:g} s")


class JobKeeper:
    """Keeps a :class:`SLURMCluster` at its job count: resubmits jobs that ended early.

    dask-jobqueue forgets a job once its workers have left the scheduler
    (``distributed.deploy.lost-worker-timeout``, 15 s) but does not submit a replacement;
    :meth:`check` does, at most every few seconds.
    """

    def __init__(self, cluster: Any, n_jobs: int) -> None:
        self.cluster = cluster
        self.n_jobs = n_jobs
        self._last = time.monotonic()
        #: Jobs submitted again so far (for the progress log and tests).
        self.resubmitted = 0

    def check(self) -> None:
        now = time.monotonic()
        if now - self._last < _KEEP_EVERY_S:
            return
        self._last = now
        live = len(self.cluster.workers)
        if live < self.n_jobs:
            # ``scale`` opens every job of the plan that is not open: the forgotten ones.
            with contextlib.suppress(Exception):
                self.cluster.scale(jobs=self.n_jobs)
                self.resubmitted += self.n_jobs - live
