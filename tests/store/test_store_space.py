"""The store file gives pruned space back: incremental auto-vacuum, and ``vacuum_store``."""

from __future__ import annotations

import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from lamarckctl.errors import StoreError
from lamarckctl.learn.state import CmaState
from lamarckctl.store import NewIndividual, PopulationEntry, Store
from lamarckctl.store.space import store_space, vacuum_store

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
N = 300  # a dense-f64 C of 720 kB per individual


def _state(seed: int) -> CmaState:
    rng = np.random.default_rng(seed)
    a = rng.normal(scale=1e-3, size=(N, N))
    return CmaState(
        mean=rng.normal(size=N),
        sigma=0.4,
        cov=np.eye(N) + a @ a.T,
        p_sigma=np.zeros(N),
        p_c=np.zeros(N),
    )


def _fill(path: Path, individuals: int = 12) -> tuple[Store, int, list[int]]:
    store = Store.open(path, create=True)
    exp = store.create_experiment("big", {"store": {"codec": "dense-f64"}})
    run = store.create_run(exp.id, "darwin", False, seed=1).id
    ids = [
        store.add_individual(
            NewIndividual(
                run_id=run,
                generation=0,
                slot=k,
                origin="init",
                genotype='{"type":"core"}',
                genotype_hash=f"h{k}",
                n_modules=5,
                n_hinges=4,
                n_params=N,
                descriptors=[0.5] * 8,
                viable=True,
                fitness=float(k),
                start_state=_state(1000 + k),
                final_state=_state(k),
            )
        )
        for k in range(individuals)
    ]
    store.commit_generation(run, 0, [PopulationEntry(ids[0], rank=0)])
    return store, run, ids


def test_pruned_covariances_leave_the_file(tmp_path: Path) -> None:
    path = tmp_path / "s.db"
    store, run, ids = _fill(path)
    with store:
        full = store.space()
        assert full.auto_vacuum == "incremental" and full.free_pages == 0
        assert store.prune_covariances(run, "none") == 2 * (len(ids) - 1)
        freed = store.space()
        # The live data shrank, the file did not: the pages are on the free list ...
        assert freed.free_bytes > 0.8 * 2 * (len(ids) - 1) * 8 * N * N
        assert store.reclaim_space() == freed.free_pages
        after = store.space()
        assert after.free_pages == 0
        # ... and now the file is smaller by about what was freed (the log aside).
        assert after.file_bytes <= full.file_bytes - 0.9 * freed.free_bytes
        assert store.get_cma_state(ids[0], "final") is not None
    assert sqlite3.connect(path).execute("PRAGMA integrity_check").fetchone() == ("ok",)


def test_vacuum_converts_an_old_store_and_keeps_its_data(tmp_path: Path) -> None:
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / "store-0002.db", path)
    con = sqlite3.connect(path)
    before = sorted(con.execute("SELECT individual_id, phase, cov FROM cma_state").fetchall())
    con.close()
    assert store_space(path).auto_vacuum == "none"
    result = vacuum_store(path)
    assert result.after.auto_vacuum == "incremental" and result.after.free_pages == 0
    con = sqlite3.connect(path)
    after = sorted(con.execute("SELECT individual_id, phase, cov FROM cma_state").fetchall())
    assert after == before
    con.close()


def test_vacuum_refuses_what_is_not_a_store(tmp_path: Path) -> None:
    text = tmp_path / "notes.txt"
    text.write_text("not a database\n" * 100)
    with pytest.raises(StoreError, match="not a lamarckctl store"):
        vacuum_store(text)
    assert text.read_text() == "not a database\n" * 100
    with pytest.raises(StoreError, match="no store at"):
        vacuum_store(tmp_path / "missing.db")
    with pytest.raises(StoreError, match="only a store file"):
        vacuum_store(":memory:")
