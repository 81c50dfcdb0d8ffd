"""Whole runs on Dask: the same store as inline, through a killed worker and a lost scheduler."""

from __future__ import annotations

import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

pytest.importorskip("distributed")

from lamarckctl.cli.main import app  # noqa: E402
from lamarckctl.config import load_config  # noqa: E402
from lamarckctl.driver import Driver  # noqa: E402
from lamarckctl.driver.setup import open_store  # noqa: E402
from lamarckctl.errors import LamarckError  # noqa: E402
from lamarckctl.workers import ProgressEvent  # noqa: E402
from lamarckctl.workers.dask_backend import DaskWorkers  # noqa: E402

RUN = ["run", "--inheritance", "lamarck", "--novelty", "--seed", "1", "--preset", "test"]
# Columns that say when, where or how long, not what: they differ between any two runs.
VOLATILE = {
    "created_at",
    "started_at",
    "finished_at",
    "heartbeat_at",
    "driver_host",
    "driver_pid",
    "wall_s",
    "message",
}
ID_COLUMNS = {"individual_id", "child_id", "parent_id"}


def digest(path: Path) -> dict[str, list[tuple[Any, ...]]]:
    """Every table of a store, rows sorted, ids replaced by (run, generation, slot).

    Individual ids follow the order results arrived in, which depends on scheduling; the key
    of an individual does not.
    """
    con = sqlite3.connect(path)
    try:
        ids = con.execute("SELECT id, run_id, birth_generation, slot FROM individual")
        key = {i: (r, g, s) for i, r, g, s in ids}
        tables = [
            t
            for (t,) in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
            if t != "lamarckctl_alembic_version"
        ]
        out: dict[str, list[tuple[Any, ...]]] = {}
        for table in tables:
            cols = [c[1] for c in con.execute(f"PRAGMA table_info({table})")]
            rows = []
            for row in con.execute(f"SELECT * FROM {table}"):
                kept = []
                for col, value in zip(cols, row, strict=True):
                    if col in VOLATILE or (table == "individual" and col == "id"):
                        continue
                    kept.append(key[value] if col in ID_COLUMNS else value)
                rows.append(tuple(kept))
            out[table] = sorted(rows, key=repr)
        return out
    finally:
        con.close()


def _cli(db: Path, *args: str) -> None:
    result = CliRunner().invoke(app, ["--db", str(db), *args])
    assert result.exit_code == 0, result.output


@pytest.fixture(scope="module")
def inline_store(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[tuple[Any, ...]]]:
    db = tmp_path_factory.mktemp("inline") / "inline.db"
    _cli(db, *RUN, "--backend", "inline")
    snapshot = digest(db)
    assert any(row for row in snapshot["cma_state"]), "the reference run learned nothing"
    return snapshot


def test_a_run_on_a_local_cluster_stores_what_inline_stores(
    tmp_path: Path, inline_store: dict
) -> None:
    db = tmp_path / "dask.db"
    _cli(db, *RUN, "--cluster", "local:2")
    assert digest(db) == inline_store


def _driver_run(db: Path, workers_for) -> tuple[Any, list]:
    """Create the test run in a fresh store and drive it on ``workers_for(on_progress)``."""
    store, exp = open_store(db, create_with=load_config(None, "test"), name="test")
    assert exp is not None
    with store:
        run = store.create_run(exp.id, "lamarck", True, 1)
        events: list[ProgressEvent] = []
        with workers_for(events.append) as workers:
            try:
                Driver(store, workers).run([run.id])
            except LamarckError as exc:
                return exc, events
        return None, events


def test_a_killed_worker_mid_run_changes_nothing_in_the_store(
    tmp_path: Path, inline_store: dict
) -> None:
    db = tmp_path / "killed.db"
    killed: list[int] = []

    def workers_for(sink):
        holder: dict[str, DaskWorkers] = {}

        def on_progress(event: ProgressEvent) -> None:
            sink(event)
            if killed:
                return
            # This lifetime is running now: kill the worker process that runs it.
            prefix = f"lifetime-r{event.run_id}-{event.key}-"
            workers = holder["w"]
            for address, keys in workers.client.processing().items():
                if any(str(k).startswith(prefix) for k in keys):
                    pid = workers.worker_pids()[address]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return

        holder["w"] = DaskWorkers("local:2", on_progress=on_progress)
        return holder["w"]

    error, _ = _driver_run(db, workers_for)
    assert error is None
    assert len(killed) == 1
    assert digest(db) == inline_store


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_a_lost_scheduler_leaves_the_run_interrupted_and_resumable(
    tmp_path: Path, inline_store: dict
) -> None:
    db = tmp_path / "lost.db"
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bindir = Path(sys.executable).parent
    quiet: dict[str, Any] = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen(
        [bindir / "dask", "scheduler", "--host", "127.0.0.1", "--port", str(port),
         "--no-dashboard"], **quiet)  # fmt: skip
    worker = subprocess.Popen(
        [bindir / "dask", "worker", address, "--nthreads", "1", "--no-dashboard"], **quiet
    )
    try:

        def workers_for(sink):
            def on_progress(event: ProgressEvent) -> None:
                sink(event)
                # Once generation 0 is committed, the scheduler goes away mid-generation 1.
                if event.key.generation >= 1 and scheduler.poll() is None:
                    scheduler.kill()
                    scheduler.wait(timeout=30)

            workers = DaskWorkers(address, on_progress=on_progress, connect_timeout_s=60)
            workers.client.wait_for_workers(1, timeout=60)
            return workers

        t0 = time.monotonic()
        error, _ = _driver_run(db, workers_for)
        assert scheduler.poll() is not None, "the scheduler was never killed"
        assert error is not None and "lost the connection to the Dask scheduler" in str(error)
        assert time.monotonic() - t0 < 120
        con = sqlite3.connect(db)
        status, generation = con.execute("SELECT status, current_generation FROM run").fetchone()
        con.close()
        assert status == "interrupted"
        assert generation == 0
    finally:
        for proc in (worker, scheduler):
            proc.kill()
            proc.wait(timeout=30)

    _cli(db, "resume", "--backend", "inline")
    assert digest(db) == inline_store
