"""Kill and resume: a run killed anywhere and resumed equals the uninterrupted run (SPEC §11)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from drivertools import drive, make_store, snapshot

from lamarckctl.store.api import Store

SCRIPT = Path(__file__).with_name("killrun_script.py")


def _kill_at(path: Path, point: str, n: int) -> int:
    """Run the kill script; its return code (-9 when it was killed)."""
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), str(path), point, str(n)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(SCRIPT.parent)},
    )
    assert proc.returncode in (0, -signal.SIGKILL), proc.stderr[-2000:]
    return proc.returncode


def test_killed_three_times_then_resumed_equals_the_uninterrupted_run(tmp_path, reference):
    path = tmp_path / "killed.db"
    make_store(path)
    # Inside a transaction early in generation 0 (rolled back), then mid-generation 1 after
    # an individual was committed, then right after a generation boundary.
    assert _kill_at(path, "commit", 6) == -signal.SIGKILL
    with Store.open(path, readonly=True) as st:
        assert {r.status.value for r in st.list_runs()} == {"running"}  # the driver died
    assert _kill_at(path, "individual", 7) == -signal.SIGKILL
    assert _kill_at(path, "generation", 2) == -signal.SIGKILL
    with Store.open(path, readonly=True) as st:
        partial = st.count_rows()["individual"]
    assert 0 < partial < sum(len(r["individuals"]) for r in reference.values())
    outcomes = drive(path)  # resume every unfinished run
    assert {o.status for o in outcomes} == {"done"}
    assert snapshot(path) == reference


def test_a_kill_inside_a_commit_leaves_nothing_half_written(tmp_path):
    path = tmp_path / "half.db"
    make_store(path)
    assert _kill_at(path, "commit", 4) == -signal.SIGKILL
    with Store.open(path, readonly=True) as st:
        rows = st.count_rows()
        inds = [i for r in st.list_runs() for i in st.individuals(r.id)]
        # Every stored individual is complete: a learned one has both CMA states and a curve.
        ok = [i for i in inds if i.status.value == "ok"]
        assert rows["cma_state"] == 2 * len(ok)
        assert rows["best_params"] == len(ok)


@pytest.mark.slow
@pytest.mark.parametrize("n", [2, 3, 5, 8, 9, 11, 13])
def test_killed_at_many_commits_then_resumed_equals_the_uninterrupted_run(tmp_path, reference, n):
    path = tmp_path / "many.db"
    make_store(path)
    point = n
    while _kill_at(path, "commit", point) == -signal.SIGKILL:
        point += n  # each life gets further before it dies
    drive(path)
    assert snapshot(path) == reference
