"""The studies' committed rows reproduce: rerunning one run gives its final fitness.

docs/replication/runs.csv and docs/inheritance/runs.csv hold one row per run of the replication
campaign (studies/replication/replicate.sh) and of the inheritance study
(studies/inheritance/inheritance.sh). Any row must be reproducible by rerunning that single run in
a fresh store; these tests rerun one of each (the first Darwinian run without novelty, whose
lifetimes do not depend on stored states, and the first `lamarck-scaled` run, whose starts are the
most derived ones) and compare the final mean and max locomotion fitness to 1e-9. Each takes about
seven minutes on two cores, so they are slow-marked (`make test-slow`).

A run is also a function of the floating-point arithmetic (docs/reproducing.md), so a row can
only be checked where the fingerprint recorded beside the rows (docs/STUDY/machine.json) matches
this machine's: the key of `lamarckctl fingerprint --json` (portable arithmetic: any x86-64 CPU
with AVX2 and FMA and the `reproducible` versions), or for studies recorded before it, the
fitnesses of scripts/fingerprint.py's fixed lifetime. Elsewhere the test is skipped and says why.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _load_fingerprint_module():
    path = ROOT / "scripts" / "fingerprint.py"
    spec = importlib.util.spec_from_file_location("fingerprint", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _skip_unless_same_arithmetic(study: str) -> None:
    recorded = DOCS / study / "machine.json"
    if not recorded.exists():
        pytest.skip(f"docs/{study}/machine.json is missing: its rows' arithmetic is unknown")
    theirs = json.loads(recorded.read_text())
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    if "key" in theirs:  # `lamarckctl fingerprint --json`: compare the keys
        out = subprocess.run(
            [sys.executable, "-m", "lamarckctl", "fingerprint", "--json"],
            check=True, capture_output=True, text=True, env=env,
        )  # fmt: skip
        mine = json.loads(out.stdout)
        if mine["key"] != theirs["key"]:
            pytest.skip(
                f"this machine's arithmetic ({mine['key']}) differs from the one that made "
                f"docs/{study}/runs.csv ({theirs['key']}); `lamarckctl fingerprint` says how"
            )
        return
    # The earlier format (scripts/fingerprint.py): one fixed lifetime's fitnesses, in a process
    # of its own, as the study computed it.
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "fingerprint.py")],
        check=True, capture_output=True, text=True, env=env,
    )  # fmt: skip
    mine = json.loads(out.stdout)
    fp = _load_fingerprint_module()  # for its comparison only
    if not fp.matches(mine, theirs):
        pytest.skip(
            f"this machine's arithmetic differs from the one that made docs/{study}/runs.csv "
            f"(fingerprint best {mine['best']} here, {theirs['best']} there)"
        )


def _rows(study: str) -> list[dict[str, str]]:
    with (DOCS / study / "runs.csv").open(newline="") as fh:
        return [r for r in csv.DictReader(fh) if r["status"] == "done"]


def _final(db: Path) -> tuple[float, float]:
    from lamarckctl.store.api import Store

    with Store.open(db, readonly=True) as st:
        (run,) = st.list_runs()
        last = st.generation_stats(run.id)[-1]
        return last.mean_fitness, last.max_fitness


@pytest.mark.slow
@pytest.mark.timeout(3600)
@pytest.mark.parametrize(
    ("study", "condition"),
    [
        ("replication", "darwin,no-novelty"),
        ("inheritance", "lamarck-scaled,novelty"),
    ],
)
def test_a_committed_row_is_reproduced_by_rerunning_its_run(tmp_path, study, condition):
    if not (DOCS / study / "runs.csv").exists():
        pytest.skip(f"the {study} study has not been committed")
    _skip_unless_same_arithmetic(study)
    row = next(r for r in _rows(study) if r["condition"] == condition)
    inheritance, objective = condition.split(",")
    db = tmp_path / "rerun.db"
    cmd = [
        sys.executable, "-m", "lamarckctl", "--db", str(db), "run", "--preset", "replication",
        "--inheritance", inheritance, f"--{objective}", "--seed", row["seed"], "--workers", "2",
    ]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    subprocess.run(cmd, check=True, env=env, capture_output=True, cwd=tmp_path)
    mean, best = _final(db)
    assert mean == pytest.approx(float(row["final_mean_fitness"]), abs=1e-9)
    assert best == pytest.approx(float(row["final_max_fitness"]), abs=1e-9)
