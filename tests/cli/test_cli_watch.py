"""Watching runs from another terminal: progress in ``inspect runs``, and ``run``'s log lines."""

from __future__ import annotations

import io
import json
import os
import re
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


# -- one ETA --------------------------------------------------------------------------------------
def test_the_eta_is_the_median_gap_times_the_lifetimes_left():
    from lamarckctl.driver.pace import PACE_OF, eta_s, viable_share

    assert eta_s([0.0], 10) is None  # one lifetime sets no pace yet
    assert eta_s([0.0, 2.0, 3.0, 7.0], 10) == pytest.approx(10 * 2.0)
    assert eta_s([0.0, 2.0, 3.0, 7.0], 10, viable_share(8, 6)) == pytest.approx(10 * 0.75 * 2.0)
    # Only the latest PACE_OF lifetimes count: an early slow start is forgotten.
    times = [0.0, 100.0] + [100.0 + i for i in range(1, PACE_OF + 1)]
    assert eta_s(times, 5) == pytest.approx(5.0)
    assert eta_s([0.0, 1.0], 0) == 0.0


def test_the_progress_bars_eta_is_inspect_runs_eta(runner, halfway):
    # The bars used rich's own estimate (speed over the bar, non-viable bodies counted as
    # instant work) and disagreed with `inspect runs`; both now take the pace of the latest
    # lifetimes' commits, and the bar counts non-viable bodies only in the viable share.
    from lamarckctl.cli.runview import _EtaColumn, eta_text
    from lamarckctl.driver.pace import eta_s, viable_share

    clock = _Clock()
    view = RunView(Console(file=io.StringIO()), {1: RunInfo("run 1", 4, 4, 2)}, live=True,
                   clock=clock)  # fmt: skip
    with view:
        view.generation_started(1, 0, todo=4, total=4)
        for slot, (gap, status) in enumerate([(0, "ok"), (3, "ok"), (0, "nonviable"), (5, "ok")]):
            clock.now += gap
            view.individual_done(1, 0, slot, status, 0.1)
        # 12 individuals in all, 4 committed, 3 of them learned; commits at 0, 3 and 8 s.
        assert view.eta_s(1) == pytest.approx(eta_s([0.0, 3.0, 8.0], 8, viable_share(4, 3)))
        assert view.eta_s(1) == pytest.approx(8 * 0.75 * 4.0)
        assert view._bars is not None
        task = view._bars.tasks[0]
        assert _EtaColumn().render(task).plain == eta_text(24.0) == "0:00:24"

    # inspect runs, on a stored run, computes the same function of its stored commit times.
    path, run_id = halfway
    with Store.open(path) as st:
        st.claim_run(run_id, socket.gethostname(), os.getpid())
        activity = st.run_activity(run_id)
        committed = sum(activity.per_generation.values())
        want = eta_s([t.timestamp() for t in activity.recent], 12 - committed,
                     viable_share(committed, activity.learned))  # fmt: skip
    (row,) = _runs(runner, path)
    assert row["eta_s"] == pytest.approx(want, rel=1e-9, abs=1e-9)


# -- inspect runs --watch -----------------------------------------------------------------------
def test_watch_refreshes_until_ctrl_c(runner, halfway, monkeypatch):
    import lamarckctl.cli.runsview as runsview

    path, run_id = halfway
    sleeps: list[float] = []

    def sleep(seconds: float) -> None:
        sleeps.append(seconds)
        if len(sleeps) == 1:  # between the two frames, a driver takes the run
            with Store.open(path) as st:
                st.claim_run(run_id, socket.gethostname(), os.getpid())
            return
        raise KeyboardInterrupt  # Ctrl-C

    monkeypatch.setattr(runsview.time, "sleep", sleep)
    res = runner.invoke(app, ["--db", str(path), "inspect", "runs", "--watch", "--interval", "0.5"])
    assert res.exit_code == 130 and "interrupted" in res.stderr
    assert sleeps == [0.5, 0.5]
    frames = re.split(r"experiment '\w+' at \d\d:\d\d:\d\d, every 0.5 s", res.stdout)[1:]
    assert len(frames) == 2
    assert "interrupted" in frames[0] and "running" not in frames[0]
    assert "running" in frames[1] and "g1 2/4" in frames[1]


def test_watch_refuses_json_and_bad_intervals(runner, halfway):
    path, _ = halfway
    res = runner.invoke(app, ["--db", str(path), "inspect", "runs", "--watch", "--json"])
    assert res.exit_code == 2 and "at most one of --watch and --json" in res.stderr
    res = runner.invoke(app, ["--db", str(path), "inspect", "runs", "-w", "--interval", "0"])
    assert res.exit_code == 2 and "--interval: must be between 0.2 and 3600 seconds" in res.stderr
