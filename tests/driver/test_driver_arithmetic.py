"""The store knows the arithmetic: runs, drivers and workers recorded; mixing refused or recorded.

A run whose stored fingerprint is edited to another machine's stands in for a run made
elsewhere: `resume` refuses it with one line naming both, unless --allow-mixed-arithmetic, which
records the mix. A worker whose arithmetic is not the run's refuses its task before learning,
and the driver stops with the runs left as they were.
"""

from __future__ import annotations

import dataclasses
import sqlite3

import pytest
from drivertools import drive, make_store, snapshot
from typer.testing import CliRunner

from lamarckctl.arithmetic import current
from lamarckctl.cli.main import app
from lamarckctl.errors import ArithmeticMismatchError
from lamarckctl.store.api import Store
from lamarckctl.workers import InlineWorkers

OTHER = "0123456789abcdef"


def _make_elsewhere(path, run_id: int) -> None:
    """Edit the run's arithmetic to another machine's (as if it was learned there)."""
    con = sqlite3.connect(path)
    with con:
        con.execute(
            "INSERT INTO fingerprint (key, summary, payload, created_at) VALUES (?, ?, '{}', "
            "'2026-01-01 00:00:00')",
            (OTHER, f"{OTHER} (SkylakeX kernels, X86_V4 ufuncs, elsewhere)"),
        )
        con.execute("UPDATE run SET fingerprint = ? WHERE id = ?", (OTHER, run_id))
    con.close()


def _interrupted_elsewhere(path) -> int:
    """A Darwinian run left interrupted on another machine's arithmetic; its id."""
    (run_id,) = make_store(path, conditions=(("darwin", False, 3),))
    _make_elsewhere(path, run_id)
    con = sqlite3.connect(path)
    with con:
        con.execute("UPDATE run SET status = 'interrupted' WHERE id = ?", (run_id,))
    con.close()
    return run_id


def _rows(path, sql: str) -> list[tuple]:
    con = sqlite3.connect(path)
    try:
        return con.execute(sql).fetchall()
    finally:
        con.close()


def test_a_run_records_its_arithmetic_its_driver_and_the_workers_of_its_lifetimes(tmp_path):
    path = tmp_path / "s.db"
    (run_id,) = make_store(path, conditions=(("lamarck", True, 3),))
    drive(path)
    here = current()
    with Store.open(path, readonly=True) as st:
        ra = st.run_arithmetic(run_id)
        learned = [i for i in st.individuals(run_id) if i.status.value == "ok"]
        assert st.fingerprint_payload(here.key)["probe"] == here.payload["probe"]
    assert ra.fingerprint == here.key and not ra.mixed and ra.unrecorded == 0
    assert [(w.kind, w.fingerprint) for w in ra.workers] == [
        ("driver", here.key),
        ("worker", here.key),
    ]
    assert ra.workers[1].lifetimes == len(learned) > 0
    nonviable = _rows(path, "SELECT COUNT(*) FROM individual WHERE worker_id IS NULL")[0][0]
    assert (
        nonviable == _rows(path, "SELECT COUNT(*) FROM individual WHERE status='nonviable'")[0][0]
    )


def test_resume_on_another_arithmetic_is_refused_and_changes_nothing(tmp_path):
    path = tmp_path / "s.db"
    run_id = _interrupted_elsewhere(path)
    before = snapshot(path)
    res = CliRunner().invoke(app, ["--db", str(path), "resume", "--run", str(run_id)])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: run 1 was computed with arithmetic")
    assert OTHER in lines[0] and current().key in lines[0]
    assert "--allow-mixed-arithmetic" in lines[0]
    assert snapshot(path) == before
    assert _rows(path, "SELECT status, fingerprint, arithmetic_mixed FROM run") == [
        ("interrupted", OTHER, 0)
    ]


def test_the_explicit_flag_continues_and_records_the_mix(tmp_path):
    path = tmp_path / "s.db"
    run_id = _interrupted_elsewhere(path)
    res = CliRunner().invoke(
        app,
        [
            "--db",
            str(path),
            "resume",
            "--run",
            str(run_id),
            "--allow-mixed-arithmetic",
            "--backend",
            "inline",
        ],
    )
    assert res.exit_code == 0, res.output
    with Store.open(path, readonly=True) as st:
        ra = st.run_arithmetic(run_id)
        assert st.get_run(run_id).status.value == "done"
    assert ra.fingerprint == OTHER and ra.mixed
    assert ra.fingerprints == (OTHER, current().key)
    assert {(w.kind, w.fingerprint) for w in ra.workers} == {
        ("driver", current().key),
        ("worker", current().key),
    }
    shown = CliRunner().invoke(app, ["--db", str(path), "inspect", "run", str(run_id)])
    assert shown.exit_code == 0, shown.output
    assert "mixed" in shown.output and OTHER in shown.output and current().key in shown.output


class _ElsewhereWorkers(InlineWorkers):
    """Inline workers whose tasks expect another arithmetic: as a worker on another machine
    sees a run's tasks (its own fingerprint is not the one they name)."""

    def submit(self, task):  # type: ignore[no-untyped-def]
        return super().submit(dataclasses.replace(task, arithmetic=OTHER))


def test_a_worker_of_another_arithmetic_refuses_before_learning_and_nothing_is_lost(tmp_path):
    path = tmp_path / "s.db"
    (run_id,) = make_store(path, conditions=(("lamarck", False, 3),))
    with pytest.raises(ArithmeticMismatchError) as err:
        drive(path, workers=_ElsewhereWorkers())
    message = str(err.value)
    assert "\n" not in message and current().key in message and OTHER in message
    with Store.open(path, readonly=True) as st:
        assert st.get_run(run_id).status.value == "interrupted"
        # Nothing was learned: only non-viable bodies (never simulated) may have been stored.
        assert {i.status.value for i in st.individuals(run_id)} <= {"nonviable"}
    # The same store resumed by matching workers finishes as an unhindered run does.
    clean = tmp_path / "clean.db"
    make_store(clean, conditions=(("lamarck", False, 3),))
    drive(clean)
    drive(path)
    assert snapshot(path) == snapshot(clean)
