"""Faults the tests inject: failed lifetimes, and the worker processes of a Dask cluster to kill.

Importable from every test directory (pytest puts ``tests/`` on ``sys.path`` for its
``conftest.py``). Production code has no hooks for these: the tests reach in from here.
"""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Callable
from typing import Any

import pytest

from lamarckctl.arithmetic import current
from lamarckctl.workers import inline, lifetime
from lamarckctl.workers.tasks import LifetimeResult, LifetimeTask

INJECTED = "injected failure"


def fail_lifetimes(monkeypatch: pytest.MonkeyPatch, *keys: tuple[int, int]) -> None:
    """Make the inline back end's lifetimes of these (generation, slot) keys fail.

    A failed result with the reason :data:`INJECTED`, as a simulation failure would give,
    until the test ends; every other lifetime runs as usual.
    """
    wanted = set(keys)
    real = lifetime.run_lifetime

    def run(
        task: LifetimeTask,
        on_progress: Callable[[Any], None] | None = None,
        clock: Callable[[], float] = time.perf_counter,
    ) -> LifetimeResult:
        if (task.key.generation, task.key.slot) in wanted:
            # As a real worker's failed result: with this process's arithmetic on it.
            fp = current()
            return LifetimeResult(
                task.run_id,
                task.key,
                "failed",
                INJECTED,
                wall_s=0.0,
                fingerprint=fp.key,
                fingerprint_payload=fp.payload,
                host=socket.gethostname(),
            )
        return real(task, on_progress=on_progress, clock=clock)

    monkeypatch.setattr(inline, "run_lifetime", run)


def worker_pids(workers: Any) -> dict[str, int]:
    """Process id of each worker of Dask ``workers``, by worker address."""
    return {k: int(v) for k, v in workers.client.run(os.getpid).items()}
