"""``lamarckctl run`` and ``resume``: the users' examples and every bad input."""

from __future__ import annotations

import hashlib
import json
import socket

import pytest

from lamarckctl.cli.main import app
from lamarckctl.config import config_from_json, load_config
from lamarckctl.driver.projection import project
from lamarckctl.store.api import Store


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


class _NoWorkers:
    """Stands in for the worker pool: the driver below submits nothing to it."""

    def close(self, cancel: bool = False) -> None:
        pass


@pytest.fixture
def no_driving(monkeypatch):
    """A driver that drives nothing: the tests check what run decides, not evolution.

    Returns the run ids each command handed to the driver, in order.
    """
    calls: list[list[int]] = []

    class _Driver:
        def __init__(self, *args: object, **kwargs: object) -> None:
            pass

        def run(self, run_ids: list[int]) -> list[object]:
            calls.append(list(run_ids))
            return []

    monkeypatch.setattr("lamarckctl.driver.Driver", _Driver)
    monkeypatch.setattr("lamarckctl.workers.make_workers", lambda *a, **k: _NoWorkers())
    return calls


def test_run_without_a_store_creates_one_with_the_paper_config(runner, tmp_path, no_driving):
    db = tmp_path / "lamarckctl.db"
    res = runner.invoke(app, ["--db", str(db), "run", "--inheritance", "lamarck", "--novelty"])
    assert res.exit_code == 0, res.output
    assert f"no store at {db}: created it with the paper config" in res.stderr
    with Store.open(db, readonly=True) as st:
        (exp,) = st.list_experiments()
        assert exp.config == load_config().to_dict()
        (run,) = st.list_runs()
    assert (run.inheritance.value, run.novelty, run.seed) == ("lamarck", True, 1)
    assert no_driving == [[run.id]]


def test_without_a_seed_each_condition_gets_its_next_unused_one(runner, tmp_path, no_driving):
    db = tmp_path / "s.db"
    args = ["--db", str(db), "run", "--inheritance", "darwin", "--preset", "test"]
    assert runner.invoke(app, args).exit_code == 0
    assert runner.invoke(app, args).exit_code == 0
    assert runner.invoke(app, [*args, "--novelty"]).exit_code == 0
    with Store.open(db, readonly=True) as st:
        seeds = [(r.novelty, r.seed) for r in st.list_runs()]
    assert seeds == [(False, 1), (False, 2), (True, 1)]


def test_conditions_all_and_seed_ranges_make_every_run(runner, tmp_path, no_driving):
    db = tmp_path / "all.db"
    res = runner.invoke(
        app, ["--db", str(db), "run", "--conditions", "all", "--seeds", "1-2,5", "--preset", "test"]
    )
    assert res.exit_code == 0, res.output
    (runs,) = no_driving
    with Store.open(db, readonly=True) as st:
        labels = {(r.inheritance.value, r.novelty, r.seed) for r in st.list_runs() if r.id in runs}
    assert len(runs) == len(labels) == 12 and ("lamarck", True, 5) in labels


def test_dry_run_creates_nothing(runner, tmp_path):
    db = tmp_path / "dry.db"
    res = runner.invoke(app, ["--db", str(db), "run", "--conditions", "all", "--dry-run", "--json"])
    assert res.exit_code == 0, res.output
    assert "would create store" in res.stderr
    assert '"action": "new"' in res.stdout
    assert not db.exists()


def test_dry_run_says_how_long_at_a_measured_rate(runner, tmp_path, finished_store):
    # A new store: the physics of a 12-hinge body, measured there and then.
    db = tmp_path / "dry.db"
    args = ["run", "--inheritance", "darwin", "--seeds", "1-4", "--preset", "test", "--dry-run"]
    doc = json.loads(runner.invoke(app, ["--db", str(db), *args, "-j", "2", "--json"]).stdout)
    time, per_run = doc["projected"]["time"], doc["projected"]["per_run"]
    assert time["steps_per_core_s"] > 0 and "measured just now" in time["measured"]
    hours = per_run["physics_steps"] / time["steps_per_core_s"] / 3600
    assert time["core_hours_per_run"] == pytest.approx(hours)
    assert time["core_hours"] == pytest.approx(4 * hours) and time["workers"] == 2
    assert time["hours"] == pytest.approx(2 * hours)
    # A new run has no id yet: its run column says so, not "new" twice.
    table = runner.invoke(app, ["--db", str(db), *args])
    row = next(ln for ln in table.stdout.splitlines() if ln.startswith("darwin,no-novelty"))
    assert row.split()[:4] == ["darwin,no-novelty", "1", "-", "new"]
    assert "time: about" in table.stdout and "core time per run" in table.stdout
    # A store with lifetimes: the pace of its own lifetimes (their wall time, CMA-ES included).
    res = runner.invoke(
        app, ["--db", str(finished_store), "run", "--inheritance", "lamarck", "--dry-run", "--json"]
    )
    assert res.exit_code == 0, res.output
    time = json.loads(res.stdout)["projected"]["time"]
    with Store.open(finished_store, readonly=True) as st:
        (run,) = st.list_runs()
        activity = st.run_activity(run.id)
        cfg = config_from_json(st.get_experiment(run.experiment_id).config)
    steps = project(cfg).steps_per_lifetime
    want = steps / activity.mean_wall_s
    assert time["steps_per_core_s"] == pytest.approx(want)
    assert f"this experiment's {activity.learned} lifetimes so far" in time["measured"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--conditions", "lamarck,fast"], "error: --conditions 'lamarck,fast' is not a condition"),
        (["--inheritance", "lamarck", "--seeds", "1-x"], "error: --seeds: '1-x' is not a seed"),
        (["--inheritance", "baldwin"], "error: --inheritance: must be darwin or lamarck"),
        ([], "error: say what to run: --inheritance darwin|lamarck"),
        (["--inheritance", "darwin", "--backend", "gpu"], "error: --backend: must be one of"),
        (["--inheritance", "darwin", "--seed", "1", "--seeds", "2"], "error: use either --seed"),
        (["--inheritance", "darwin", "--preset", "huge"], "error: preset 'huge' is unknown"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_creates_no_store(runner, tmp_path, args, message):
    db = tmp_path / "none.db"
    res = runner.invoke(app, ["--db", str(db), "run", *args])
    assert res.exit_code == 2, res.output
    assert res.stderr.startswith(message)
    assert len(res.stderr.strip().splitlines()) == 1
    assert not db.exists()


def test_bad_input_leaves_an_existing_store_unchanged(runner, finished_store):
    before = _digest(finished_store)
    res = runner.invoke(
        app, ["--db", str(finished_store), "run", "--conditions", "all,nope", "--seeds", "1"]
    )
    assert res.exit_code == 2
    assert _digest(finished_store) == before


def test_running_a_finished_run_says_so_and_exits_0(runner, finished_store):
    with Store.open(finished_store, readonly=True) as st:
        rows = st.count_rows()
    res = runner.invoke(
        app, ["--db", str(finished_store), "run", "--inheritance", "darwin", "--seed", "1"]
    )
    assert res.exit_code == 0, res.output
    assert "run 1 (darwin,no-novelty, seed 1) is already done" in res.stderr
    with Store.open(finished_store, readonly=True) as st:
        assert st.count_rows() == rows
    res = runner.invoke(app, ["--db", str(finished_store), "resume", "--run", "1"])
    assert res.exit_code == 0 and "run 1 is already done" in res.stderr


def test_commands_that_need_a_store_say_it_is_missing(runner, tmp_path):
    db = tmp_path / "missing.db"
    for args in (["resume"], ["inspect", "runs"], ["inspect", "best"]):
        res = runner.invoke(app, ["--db", str(db), *args])
        assert res.exit_code == 2, args
        assert res.stderr.startswith(f"error: no store at {db}")
    assert not db.exists()


def test_resume_without_arguments_takes_every_interrupted_run(runner, tmp_path, no_driving):
    db = tmp_path / "r.db"
    runner.invoke(app, ["--db", str(db), "init", "--preset", "test"])
    with Store.open(db) as st:
        a = st.create_run(1, "darwin", False, 1)
        b = st.create_run(1, "lamarck", True, 1)
        st.set_run_status(b.id, "interrupted", "stopped by Ctrl-C")
    assert runner.invoke(app, ["--db", str(db), "resume"]).exit_code == 0
    assert runner.invoke(app, ["--db", str(db), "resume", "--all"]).exit_code == 0
    assert no_driving == [[b.id], [a.id, b.id]]
    nothing = runner.invoke(app, ["--db", str(db), "resume", "--run", str(a.id), "--all"])
    assert nothing.exit_code == 2


def test_a_run_drives_to_done_and_prints_its_summary(finished_store, runner):
    res = runner.invoke(app, ["--db", str(finished_store), "inspect", "runs", "--json"])
    assert res.exit_code == 0
    assert '"status": "done"' in res.stdout and '"generation": 2' in res.stdout


def test_a_preset_the_store_has_no_experiment_for_is_refused(runner, tmp_path):
    db = tmp_path / "p.db"
    assert runner.invoke(app, ["--db", str(db), "init", "--preset", "test"]).exit_code == 0
    before = _digest(db)
    res = runner.invoke(
        app, ["--db", str(db), "run", "--inheritance", "darwin", "--preset", "demo"]
    )
    assert res.exit_code == 2
    assert "no experiment in the store has the config asked for" in res.stderr
    assert _digest(db) == before


def test_ctrl_c_exits_130_and_leaves_the_run_interrupted(tmp_path, tiny_toml):
    import signal
    import sqlite3
    import subprocess
    import sys
    import time

    db = tmp_path / "c.db"
    lamarckctl = [sys.executable, "-m", "lamarckctl", "--db", str(db)]
    subprocess.run([*lamarckctl, "init", "--config", str(tiny_toml)], check=True)
    proc = subprocess.Popen(
        [*lamarckctl, "run", "--inheritance", "lamarck", "--seed", "1", "--backend", "inline"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    committed = 0
    while committed == 0 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)  # polling the store for the first committed individual
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as con:
            committed = con.execute("SELECT COUNT(*) FROM individual").fetchone()[0]
    assert proc.poll() is None, "the run ended before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted by Ctrl-C: run 1 can continue with `lamarckctl resume`" in err
    assert "Traceback" not in err
    assert "interrupted" in out  # the summary table
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as con:
        assert con.execute("SELECT status FROM run").fetchone()[0] == "interrupted"


def test_run_and_resume_take_a_cluster_and_check_it_before_touching_the_store(runner, tmp_path):
    dask = pytest.importorskip("dask")
    pytest.importorskip("distributed")
    path = tmp_path / "none.db"
    base = ["--db", str(path), "run", "--inheritance", "darwin", "--preset", "test"]
    for extra, message in [
        (["--cluster", "local:0"], "--cluster: local:N needs a worker count"),
        (["--cluster", "head:8786"], "--cluster: expected local:N"),
        (["--cluster", "local:2", "--backend", "process"], "either --cluster or --backend"),
        (["--cluster", "local:2", "--workers", "2"], "--workers: not used with --cluster"),
        (["--cluster", str(tmp_path / "missing.json")], "missing.json does not exist"),
    ]:
        result = runner.invoke(app, [*base, *extra])
        assert result.exit_code == 2, result.output
        assert message in result.output
    assert not path.exists()
    with socket.socket() as s:  # a port no scheduler listens on
        s.bind(("127.0.0.1", 0))
        port = int(s.getsockname()[1])
    assert runner.invoke(app, ["--db", str(path), "init", "--preset", "test"]).exit_code == 0
    with Store.open(path) as st:
        st.create_run(1, "lamarck", True, 3)
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        result = runner.invoke(
            app, ["--db", str(path), "resume", "--all", "--cluster", f"tcp://127.0.0.1:{port}"]
        )
    assert result.exit_code == 1
    assert f"no Dask scheduler answered at tcp://127.0.0.1:{port}" in result.output
