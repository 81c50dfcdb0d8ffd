"""The replication study's committed rows reproduce: rerunning one run gives its final fitness.

docs/replication/runs.csv holds one row per run of the campaign (scripts/replicate.sh). Any row
must be reproducible by rerunning that single run in a fresh store; this test reruns one (the
first Darwinian run without novelty, whose lifetimes do not depend on stored states) and
compares its final mean and max locomotion fitness to 1e-9. It takes about ten minutes on two
cores, so it is slow-marked (`make test-slow`).
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "docs" / "replication" / "runs.csv"


def _rows() -> list[dict[str, str]]:
    with RUNS.open(newline="") as fh:
        return [r for r in csv.DictReader(fh) if r["status"] == "done"]


def _final(db: Path) -> tuple[float, float]:
    from lamarckctl.store.api import Store

    with Store.open(db, readonly=True) as st:
        (run,) = st.list_runs()
        last = st.generation_stats(run.id)[-1]
        return last.mean_fitness, last.max_fitness


@pytest.mark.slow
@pytest.mark.timeout(3600)
@pytest.mark.skipif(not RUNS.exists(), reason="the replication campaign has not been committed")
def test_a_committed_replication_row_is_reproduced_by_rerunning_its_run(tmp_path):
    row = next(r for r in _rows() if r["condition"] == "darwin,no-novelty")
    db = tmp_path / "rerun.db"
    cmd = [
        sys.executable, "-m", "lamarckctl", "--db", str(db), "run", "--preset", "replication",
        "--inheritance", "darwin", "--no-novelty", "--seed", row["seed"], "--workers", "2",
    ]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    subprocess.run(cmd, check=True, env=env, capture_output=True, cwd=tmp_path)
    mean, best = _final(db)
    assert mean == pytest.approx(float(row["final_mean_fitness"]), abs=1e-9)
    assert best == pytest.approx(float(row["final_max_fitness"]), abs=1e-9)
