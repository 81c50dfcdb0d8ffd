"""Two drivers on one store at the same time, on disjoint runs (docs/cluster.md: splitting a
study across drivers): both finish, and the store holds what one driver of all the runs writes."""

from __future__ import annotations

import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

ROWS = """
SELECT r.inheritance, r.novelty, r.seed, r.status, i.birth_generation, i.slot, i.genotype_hash,
       i.status, i.fitness, i.initial_fitness, c.phase, c.mean, c.sigma, c.cov, c.cov_codec
FROM run AS r
JOIN individual AS i ON i.run_id = r.id
LEFT JOIN cma_state AS c ON c.individual_id = i.id
ORDER BY r.inheritance, r.novelty, r.seed, i.birth_generation, i.slot, c.phase
"""


def _rows(path: Path) -> list[tuple]:
    with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as con:
        return con.execute(ROWS).fetchall()


def _lamarckctl(db: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "lamarckctl", "--db", str(db), *args]


@pytest.mark.slow
def test_two_drivers_on_disjoint_runs_of_one_store_equal_one_driver(tmp_path, tiny_toml):
    run = ["run", "--inheritance", "lamarck", "--novelty", "--backend", "inline"]
    shared, single = tmp_path / "shared.db", tmp_path / "single.db"
    for db in (shared, single):
        subprocess.run(_lamarckctl(db, "init", "--config", str(tiny_toml)), check=True)
    drivers = [
        subprocess.Popen(
            _lamarckctl(shared, *run, "--seeds", seeds),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for seeds in ("1-2", "3-4")
    ]
    for proc in drivers:
        out, err = proc.communicate(timeout=600)
        assert proc.returncode == 0, err
    subprocess.run(
        _lamarckctl(single, *run, "--seeds", "1-4"), check=True, capture_output=True, timeout=600
    )
    rows = _rows(shared)
    assert {row[3] for row in rows} == {"done"}
    assert {row[2] for row in rows} == {1, 2, 3, 4}
    assert rows == _rows(single)
