"""Whole runs on Dask: the store of inline workers, through a killed worker and a lost scheduler."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from drivertools import drive, make_store, snapshot
from faults import worker_pids

pytest.importorskip("distributed")

from typer.testing import CliRunner  # noqa: E402

from lamarckctl.cli.main import app  # noqa: E402
from lamarckctl.errors import WorkersError  # noqa: E402
from lamarckctl.store.api import Store  # noqa: E402
from lamarckctl.workers import ProgressEvent  # noqa: E402
from lamarckctl.workers.dask_backend import DaskWorkers  # noqa: E402

#: Eight CMA generations per lifetime (the tiny runs have one): long enough to be caught
#: running. One Lamarckian run with novelty.
LONGER = {"learning": {"budget": 32, "popsize": 4}}
ONE_RUN = (("lamarck", True, 3),)


def test_a_local_cluster_gives_the_store_of_one_inline_worker(tmp_path, reference) -> None:
    path = tmp_path / "dask.db"
    make_store(path)
    outcomes = drive(path, workers=DaskWorkers("local:2"))
    assert {o.status for o in outcomes} == {"done"}
    assert snapshot(path) == reference


@pytest.fixture(scope="module")
def longer_reference(tmp_path_factory) -> dict:
    path = tmp_path_factory.mktemp("longer") / "ref.db"
    make_store(path, ONE_RUN, LONGER)
    assert [o.status for o in drive(path)] == ["done"]
    return snapshot(path)


class _KillOnce:
    """Progress sink that SIGKILLs the worker process running the first lifetime it hears of."""

    def __init__(self) -> None:
        self.workers: DaskWorkers | None = None
        self.killed: list[int] = []

    def __call__(self, event: ProgressEvent) -> None:
        if self.killed or self.workers is None or event.generation != 1:
            return
        prefix = f"lifetime-r{event.run_id}-{event.key}-"
        processing = self.workers.client.processing()
        running = [
            w for w, keys in processing.items() if any(str(k).startswith(prefix) for k in keys)
        ]
        busy = running or [w for w, keys in processing.items() if keys]
        if busy:
            pid = worker_pids(self.workers)[busy[0]]
            os.kill(pid, signal.SIGKILL)
            self.killed.append(pid)


def test_a_worker_killed_mid_run_leaves_the_undisturbed_store(tmp_path, longer_reference) -> None:
    path = tmp_path / "killed.db"
    make_store(path, ONE_RUN, LONGER)
    killer = _KillOnce()
    killer.workers = DaskWorkers("local:2", on_progress=killer)
    outcomes = drive(path, workers=killer.workers)
    assert len(killer.killed) == 1, "no worker was caught running a lifetime"
    assert [o.status for o in outcomes] == ["done"]
    assert snapshot(path) == longer_reference


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_a_lost_scheduler_leaves_the_run_interrupted_and_resumable(
    tmp_path, longer_reference
) -> None:
    path = tmp_path / "lost.db"
    (run_id,) = make_store(path, ONE_RUN, LONGER)
    # The plain way of docs/cluster.md: a scheduler file, as on a SLURM allocation.
    file = tmp_path / "scheduler.json"
    bindir = Path(sys.executable).parent
    quiet: dict[str, Any] = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen(
        [bindir / "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
         "--no-dashboard", "--scheduler-file", file], **quiet)  # fmt: skip
    worker = subprocess.Popen(
        [bindir / "dask", "worker", "--scheduler-file", file, "--nthreads", "1",
         "--no-dashboard"], **quiet)  # fmt: skip

    def kill_scheduler(event: ProgressEvent) -> None:
        # Generation 0 is committed by now: the scheduler goes away in the middle of generation 1.
        if event.key.generation >= 1 and scheduler.poll() is None:
            scheduler.kill()
            scheduler.wait(timeout=30)

    try:
        deadline = time.monotonic() + 60
        while not file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)  # polling for the file, not waiting for a guessed time
        workers = DaskWorkers(str(file), on_progress=kill_scheduler, connect_timeout_s=60)
        workers.client.wait_for_workers(1, timeout=60)
        with pytest.raises(WorkersError, match="lost the connection to the Dask scheduler"):
            drive(path, workers=workers)
    finally:
        for proc in (worker, scheduler):
            proc.kill()
            proc.wait(timeout=30)
    with Store.open(path, readonly=True) as st:
        run = st.get_run(run_id)
        assert run.status.value == "interrupted"
        assert run.current_generation == 0
    # `lamarckctl resume` finishes it (inline here), exactly as if nothing had happened.
    result = CliRunner().invoke(app, ["--db", str(path), "resume", "--backend", "inline"])
    assert result.exit_code == 0, result.output
    assert snapshot(path) == longer_reference
