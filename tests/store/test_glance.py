"""The glance (sqlite3 alone) gives Store's answers: the same records, the same errors.

``inspect runs`` reads a store through :class:`lamarckctl.store.glance.Glance` so that it starts
without SQLAlchemy and numpy; every read it makes is held here to a read-only Store's answer on
the same store: experiments (with notes, tags and versions), runs in every status (running with
a heartbeat, extended, tagged, noted), run counts, the generation_stats view and run activity.
"""

from __future__ import annotations

import os
import shutil
import socket
import sqlite3
from pathlib import Path

import pytest
from synthetic_store import build_store

from lamarckctl.errors import ConfigError, NotFoundError, SchemaVersionError, StoreError
from lamarckctl.store import Store
from lamarckctl.store.glance import Glance
from lamarckctl.store.records import NewIndividual, NewParentLink, RunStatus


@pytest.fixture(scope="module")
def varied(tmp_path_factory) -> Path:
    """A store with two experiments and runs in every state a glance must tell apart."""
    path = tmp_path_factory.mktemp("glance") / "varied.db"
    truth = build_store(path, runs=1, generations=2)
    build_store(path, runs=1, generations=1, seed=2, name="second")
    with Store.open(path) as st:
        exp = st.find_experiment(truth.experiment)
        runs = st.list_runs(exp.id)
        done, other = runs[0], runs[1]
        st.tag_run(done.id, add=["keep", "baseline"])
        st.set_run_note(done.id, "the first one")
        st.tag_experiment(exp.id, add=["paper"])
        st.set_experiment_note(exp.id, "a note on the experiment")
        st.extend_run(other.id, 4, 2)
        held = st.claim_run(truth.unfinished_run, socket.gethostname(), os.getpid())
        for slot, wall in enumerate([1.5, 2.25, 0.75]):
            st.add_individual(_learned(st, truth.viable_id, held.id, 2, slot + 1, wall))
    return path


def _learned(st: Store, like: int, run_id: int, generation: int, slot: int, wall_s: float):
    """A learned offspring of ``like`` (its body) in ``run_id``, with a lifetime's wall time."""
    rec = st.get_individual(like)
    link = NewParentLink(like, "mutation", True, 1, 0.1)
    return NewIndividual(
        run_id, generation, slot, "mutation", rec.genotype, rec.genotype_hash, rec.n_modules,
        rec.n_hinges, rec.n_params, rec.descriptors, viable=True, initial_fitness=0.1,
        fitness=0.2, parents=(link,), wall_s=wall_s,
    )  # fmt: skip


def _pairs(path: Path):
    with Store.open(path, readonly=True) as store, Glance(path) as glance:
        yield store, glance


def test_a_glance_reads_experiments_runs_and_counts_as_a_store_does(varied: Path):
    for store, glance in _pairs(varied):
        assert glance.label == store.label
        experiments = store.list_experiments()
        assert len(experiments) == 2
        assert glance.list_experiments() == experiments
        assert any(e.tags and e.note for e in experiments)
        assert glance.run_counts() == store.run_counts()
        runs = store.list_runs()
        assert glance.list_runs() == runs
        statuses = {r.status for r in runs}
        assert {RunStatus.DONE, RunStatus.RUNNING} <= statuses
        assert any(r.tags and r.note for r in runs) and any(r.generations for r in runs)
        assert any(r.heartbeat_at is not None for r in runs)
        for exp in experiments:
            assert glance.list_runs(exp.id) == store.list_runs(exp.id)
            assert glance.find_experiment(exp.name) == store.find_experiment(exp.name)
            assert glance.find_experiment(str(exp.id)) == store.find_experiment(str(exp.id))
            assert glance.get_experiment(exp.id) == store.get_experiment(exp.id)
        for status in RunStatus:
            assert glance.list_runs(status=status) == store.list_runs(status=status)
            assert glance.list_runs(1, status.value) == store.list_runs(1, status.value)


def test_a_glance_reads_generation_stats_and_activity_as_a_store_does(varied: Path):
    for store, glance in _pairs(varied):
        learned = 0
        for run in store.list_runs():
            assert glance.generation_stats(run.id) == store.generation_stats(run.id)
            for recent in (1, 2, 30):
                theirs = store.run_activity(run.id, recent)
                assert glance.run_activity(run.id, recent) == theirs
                learned += len(theirs.recent)
        assert learned > 0, "no run has lifetimes with a wall time: the activity goes untested"


def test_a_glance_refuses_what_a_store_refuses_with_the_same_words(varied: Path, tmp_path: Path):
    for store, glance in _pairs(varied):
        for key in ("nope", "99", ""):
            with pytest.raises((NotFoundError, ConfigError)) as want:
                store.find_experiment(key)
            with pytest.raises(type(want.value)) as got:
                glance.find_experiment(key)
            assert str(got.value) == str(want.value)
        for run_id in (999, -1):
            with pytest.raises(NotFoundError) as want:
                store.run_activity(run_id)
            with pytest.raises(NotFoundError) as got:
                glance.run_activity(run_id)
            assert str(got.value) == str(want.value)
        with pytest.raises(ConfigError) as want:
            store.list_runs(status="paused")
        with pytest.raises(ConfigError) as got:
            glance.list_runs(status="paused")
        assert str(got.value) == str(want.value)

    with pytest.raises(NotFoundError):
        Glance(tmp_path / "missing.db")
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"not a database at all" * 100)
    with pytest.raises(StoreError, match="not a lamarckctl store"):
        Glance(junk)
    old = tmp_path / "old.db"
    shutil.copy(varied, old)
    with sqlite3.connect(old) as con:
        con.execute("UPDATE lamarckctl_alembic_version SET version_num = '0003'")
    with pytest.raises(SchemaVersionError) as want:
        Store.open(old, readonly=True)
    with pytest.raises(SchemaVersionError) as got:
        Glance(old)
    assert str(got.value) == str(want.value)


def test_a_glance_kept_open_follows_a_driver_that_writes(varied: Path, tmp_path: Path):
    path = tmp_path / "live.db"
    shutil.copy(varied, path)
    with Glance(path) as glance:
        run = next(r for r in glance.list_runs() if r.status is RunStatus.INTERRUPTED)
        before = glance.run_activity(run.id)
        with Store.open(path) as st:
            like = next(
                i
                for i in range(1, 1000)
                if (rec := st.get_individual(i)).viable and rec.run_id == run.id
            )
            st.add_individual(_learned(st, like, run.id, 9, 0, 3.0))
            after = glance.run_activity(run.id)  # while the writer holds the store open
        assert after.per_generation.get(9) == 1 and after.learned == before.learned + 1
