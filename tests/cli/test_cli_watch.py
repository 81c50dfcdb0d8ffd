"""Watching runs from another terminal: progress in ``inspect runs``, and ``run``'s log lines."""

from __future__ import annotations

import io
import json
import os
import socket

import pytest
from rich.console import Console

from lamarckctl.cli.main import app
from lamarckctl.cli.runview import QUIET_S, RunInfo, RunView
from lamarckctl.driver import Driver, NullProgress
from lamarckctl.store.api import Store
from lamarckctl.workers import InlineWorkers

DEAD_PID = 2**22 - 7  # above the default pid_max: no such process


class _StopAfter(NullProgress):
    """Stops the driver (as Ctrl-C would) right after the n-th committed individual."""

    def __init__(self, n: int) -> None:
        self.n = n

    def individual_done(self, run_id, generation, slot, status, fitness) -> None:
        self.n -= 1
        if self.n == 0:
            raise KeyboardInterrupt


@pytest.fixture
def halfway(runner, tmp_path, tiny_toml):
    """A tiny run stopped after 6 individuals: P_0 (4) committed, 2 of generation 1's 4."""
    path = tmp_path / "halfway.db"
    res = runner.invoke(app, ["--db", str(path), "init", "--config", str(tiny_toml)])
    assert res.exit_code == 0, res.output
    with Store.open(path) as st:
        run = st.create_run(st.list_experiments()[0].id, "lamarck", False, 1)
        with InlineWorkers() as pool, pytest.raises(KeyboardInterrupt):
            Driver(st, pool, _StopAfter(6)).run([run.id])
    return path, run.id


def _runs(runner, path) -> list[dict]:
    res = runner.invoke(app, ["--db", str(path), "inspect", "runs", "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_a_running_run_shows_its_generation_in_progress_heartbeat_and_eta(runner, halfway):
    path, run_id = halfway
    with Store.open(path) as st:  # this process is now its (live) driver
        st.claim_run(run_id, socket.gethostname(), os.getpid())
    (row,) = _runs(runner, path)
    assert row["status"] == "running"
    assert row["generation"] == 0
    assert row["in_progress"] == {"generation": 1, "done": 2, "of": 4}
    assert 0 <= row["heartbeat_age_s"] < 60
    assert row["eta_s"] is not None and row["eta_s"] > 0
    table = runner.invoke(app, ["--db", str(path), "inspect", "runs"])
    assert "g1 2/4" in table.stdout and "running" in table.stdout


def test_a_run_whose_driver_is_dead_shows_as_dead_not_running(runner, halfway):
    path, run_id = halfway
    with Store.open(path) as st:
        st.claim_run(run_id, socket.gethostname(), DEAD_PID)
    (row,) = _runs(runner, path)
    assert row["status"] == "dead" and row["eta_s"] is None
    res = runner.invoke(app, ["--db", str(path), "inspect", "runs"])
    assert "running" not in res.stdout and "dead" in res.stdout
    assert f"pid {DEAD_PID}) is gone; `lamarckctl resume` continues the run" in res.stderr


def test_an_interrupted_run_shows_what_it_kept(runner, halfway):
    path, _ = halfway
    (row,) = _runs(runner, path)
    assert row["status"] == "interrupted" and row["eta_s"] is None
    assert row["in_progress"] == {"generation": 1, "done": 2, "of": 4}


class _Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_without_a_terminal_run_logs_every_lifetime_and_at_least_every_minute():
    buf = io.StringIO()
    clock = _Clock()
    view = RunView(
        Console(file=buf, width=200), {1: RunInfo("run 1", 4, 4, 2)}, live=False, clock=clock
    )
    with view:
        view.generation_started(1, 0, todo=4, total=4)
        view.individual_submitted(1, 0, 0)
        view.individual_submitted(1, 0, 1)
        view.individual_done(1, 0, 0, "ok", 0.25)
        view.individual_done(1, 0, 2, "nonviable", 0.0)  # no lifetime, no line
        clock.now += QUIET_S - 1
        view.tick()  # not quiet for long enough yet
        lines = buf.getvalue().splitlines()
        assert lines == ["run 1 · gen 0/2 · 1/4 done · slot 0 ok, fitness 0.25"]
        clock.now += 2
        view.tick()
    last = buf.getvalue().splitlines()[-1]
    assert last == "run 1 · gen 0/2 · 2/4 done · 1 lifetime in flight"
