"""Notes, tags, extension and removal of runs and experiments; the online backup."""

from __future__ import annotations

import shutil
import sqlite3
import threading
from pathlib import Path

import pytest

from lamarckctl.errors import ConfigError, NotFoundError, RunStateError, StoreError
from lamarckctl.store import Store
from lamarckctl.store import curation as curation_module
from lamarckctl.store.backup import backup_store
from lamarckctl.store.schema import VERSION_TABLE


@pytest.fixture
def synthetic(store_truth, tmp_path):
    """A private copy of the synthetic store (every condition, two done runs each)."""
    path = tmp_path / "copy.db"
    shutil.copy(store_truth.path, path)
    return path


def _dump(path: Path) -> dict[str, list[tuple]]:
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        tables = [
            r[0]
            for r in con.execute(
                "SELECT name FROM sqlite_master WHERE type = 'table' AND name != ? "
                "AND name NOT LIKE 'sqlite_%'",
                (VERSION_TABLE,),
            )
        ]
        return {t: sorted(con.execute(f"SELECT * FROM {t}").fetchall(), key=repr) for t in tables}
    finally:
        con.close()


def _rows_of_run(path: Path, run_id: int) -> int:
    """Rows anywhere in the store that belong to ``run_id`` (directly or by its individuals)."""
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        ids = "SELECT id FROM individual WHERE run_id = ?"
        queries = [
            ("SELECT COUNT(*) FROM run WHERE id = ?", 1),
            ("SELECT COUNT(*) FROM individual WHERE run_id = ?", 1),
            ("SELECT COUNT(*) FROM population WHERE run_id = ?", 1),
            ("SELECT COUNT(*) FROM archive WHERE run_id = ?", 1),
            ("SELECT COUNT(*) FROM run_tag WHERE run_id = ?", 1),
            (f"SELECT COUNT(*) FROM cma_state WHERE individual_id IN ({ids})", 1),
            (f"SELECT COUNT(*) FROM learning_curve WHERE individual_id IN ({ids})", 1),
            (f"SELECT COUNT(*) FROM best_params WHERE individual_id IN ({ids})", 1),
            (
                f"SELECT COUNT(*) FROM parent_link WHERE child_id IN ({ids}) "
                f"OR parent_id IN ({ids})",
                2,
            ),
        ]
        return sum(con.execute(q, (run_id,) * n).fetchone()[0] for q, n in queries)
    finally:
        con.close()


# -- notes and tags ----------------------------------------------------------------------------
def test_notes_and_tags_are_stored_and_read_back(synthetic):
    with Store.open(synthetic) as st:
        exp = st.get_experiment("synthetic")
        assert st.tag_experiment(exp.id, add=["pilot", "budget:8", "pilot"]) == (
            "budget:8",
            "pilot",
        )
        assert st.tag_experiment(exp.id, remove=["pilot", "never-there"]) == ("budget:8",)
        st.set_experiment_note(exp.id, "the first study\nwith two lines")
        assert st.tag_run(3, add=["b", "a"]) == ("a", "b")
        st.set_run_note(3, "seed 100 of darwin,novelty")
        st.set_run_note(4, "to be cleared")
        st.set_run_note(4, None)
    with Store.open(synthetic, readonly=True) as st:
        exp = st.get_experiment(1)
        assert (exp.tags, exp.note) == (("budget:8",), "the first study\nwith two lines")
        assert [(e.name, e.tags) for e in st.list_experiments()] == [("synthetic", ("budget:8",))]
        by_id = {r.id: r for r in st.list_runs()}
        assert (by_id[3].tags, by_id[3].note) == (("a", "b"), "seed 100 of darwin,novelty")
        assert (by_id[4].tags, by_id[4].note) == ((), None)
        assert st.get_run(3).tags == ("a", "b")
        # SQL selects by tag
        assert st.query("SELECT run_id FROM run_tag WHERE tag = 'a'").rows == ((3,),)


@pytest.mark.parametrize(
    ("tag", "message"),
    [
        ("", "must be 1..100 characters"),
        ("x" * 101, "must be 1..100 characters"),
        ("two words", "has a space, a comma or a control character"),
        ("a,b", "has a space, a comma or a control character"),
        ("bell\a", "has a space, a comma or a control character"),
    ],
)
def test_a_tag_that_cannot_be_typed_back_is_refused_and_nothing_is_stored(synthetic, tag, message):
    with Store.open(synthetic) as st:
        with pytest.raises(ConfigError, match=message):
            st.tag_run(1, add=["fine", tag])
        assert st.get_run(1).tags == ()


def test_notes_and_tags_of_what_does_not_exist_are_not_found(synthetic):
    with Store.open(synthetic) as st:
        with pytest.raises(NotFoundError, match="no run with id 999"):
            st.tag_run(999, add=["x"])
        with pytest.raises(NotFoundError, match="no experiment with id 7"):
            st.set_experiment_note(7, "x")
        with pytest.raises(ConfigError, match="note: empty"):
            st.set_run_note(1, "   ")


# -- extension ---------------------------------------------------------------------------------
def test_extending_a_done_run_leaves_it_resumable_and_changes_nothing_it_stored(synthetic):
    before = _dump(synthetic)
    with Store.open(synthetic) as st:
        run = st.get_run(1)
        assert run.status.value == "done" and run.planned_generations(2) == 2
        with pytest.raises(ConfigError, match="planned for 2 generations; give more than 2"):
            st.extend_run(1, 2, experiment_generations=2)
        st.extend_run(1, 5, experiment_generations=2)
        run = st.get_run(1)
        assert (run.status.value, run.generations, run.planned_generations(2)) == (
            "interrupted",
            5,
            5,
        )
        assert run.finished_at is None and run.message == "extended to 5 generations"
        with pytest.raises(ConfigError, match="planned for 5 generations; give more than 5"):
            st.extend_run(1, 4, experiment_generations=2)
    after = _dump(synthetic)
    assert {t: r for t, r in after.items() if t != "run"} == {
        t: r for t, r in before.items() if t != "run"
    }


def test_a_running_run_is_not_extended(synthetic):
    with Store.open(synthetic) as st:
        st.set_run_status(2, "interrupted")
        st.claim_run(2, "elsewhere", 4242)
        with pytest.raises(RunStateError, match="run 2 is running"):
            st.extend_run(2, 9, experiment_generations=2)
        assert st.get_run(2).generations is None


# -- removal -----------------------------------------------------------------------------------
def test_removing_a_run_deletes_every_row_it_owns_and_nothing_else(synthetic):
    with Store.open(synthetic) as st:
        st.tag_run(3, add=["gone"])
        st.tag_run(4, add=["kept"])
    before = _dump(synthetic)
    owned = _rows_of_run(synthetic, 3)
    with Store.open(synthetic) as st:
        preview = st.owned_rows(run_ids=[3])
        assert sum(preview.values()) == owned and preview["run"] == 1
        assert _dump(synthetic) == before  # the preview changed nothing
        removed = st.remove([3])
        assert removed == preview
        assert [r.id for r in st.list_runs()] == [r for r in range(1, 10) if r != 3]
    assert _rows_of_run(synthetic, 3) == 0
    after = _dump(synthetic)
    for table, rows in after.items():
        gone = set(before[table]) - set(rows)
        assert len(gone) == removed.get(table, 0), table
        assert set(rows) <= set(before[table])  # nothing else changed
    con = sqlite3.connect(synthetic)
    assert con.execute("PRAGMA foreign_key_check").fetchall() == []
    con.close()


def test_removing_an_experiment_deletes_it_with_its_runs(synthetic, store_truth):
    from synthetic_store import build_store

    build_store(synthetic, name="second", runs=1, seed=5)  # a second experiment beside it
    with Store.open(synthetic) as st:
        second = st.get_experiment("second")
        kept = _dump(synthetic)
        st.tag_experiment(1, add=["old"])
        first_runs = [r.id for r in st.list_runs(1)]
        removed = st.remove(experiment_id=1)
        assert removed["experiment"] == 1 and removed["experiment_tag"] == 1
        assert removed["run"] == len(first_runs)
        assert [e.name for e in st.list_experiments()] == ["second"]
        assert {r.experiment_id for r in st.list_runs()} == {second.id}
    after = _dump(synthetic)
    second_runs = {row[0] for row in kept["run"] if row[1] == second.id}
    assert {row[0] for row in after["run"]} == second_runs
    for run_id in first_runs:
        assert _rows_of_run(synthetic, run_id) == 0


def test_a_run_held_by_a_live_driver_is_not_removed(tmp_path, synthetic):
    from datetime import timedelta

    before = _dump(synthetic)
    with Store.open(synthetic) as st:
        st.set_run_status(5, "interrupted")
        st.claim_run(5, "node7", 4242)
        held = _dump(synthetic)
        with pytest.raises(RunStateError, match=r"run 5 is held by a live driver \(node7 pid 4242"):
            st.remove([4, 5])
        with pytest.raises(RunStateError, match="run 5 is held"):
            st.remove(experiment_id=1)
        assert _dump(synthetic) == held  # refused whole: run 4 is still there too
        beat = st.get_run(5).heartbeat_at
        assert beat is not None
        # A heartbeat that aged out, or a driver known dead, holds nothing.
        assert st.remove([5], now=beat + timedelta(seconds=121))["run"] == 1
        st.set_run_status(6, "interrupted")
        st.claim_run(6, "node7", 4243)
        assert st.remove([6], known_gone={6})["run"] == 1
    assert len(before["run"]) - 2 == len(_dump(synthetic)["run"])


def test_a_removal_is_one_transaction(synthetic, monkeypatch):
    """Were a table left out of the walk, its foreign key refuses the whole removal."""
    real = curation_module._owned

    def missing_best_params(root, where):
        return [(t, c) for t, c in real(root, where) if t.name != "best_params"]

    monkeypatch.setattr(curation_module, "_owned", missing_best_params)
    before = _dump(synthetic)
    with Store.open(synthetic) as st, pytest.raises(StoreError, match="refused the write"):
        st.remove([1])
    assert _dump(synthetic) == before


def test_removing_what_does_not_exist_is_not_found(synthetic):
    with Store.open(synthetic) as st:
        with pytest.raises(NotFoundError, match="no run with id 77"):
            st.remove([1, 77])
        with pytest.raises(NotFoundError, match="no experiment with id 9"):
            st.remove(experiment_id=9)
        assert len(st.list_runs()) == 9


# -- backup ------------------------------------------------------------------------------------
def test_a_backup_is_a_whole_store_that_opens(synthetic, tmp_path):
    copy = tmp_path / "backup.db"
    result = backup_store(synthetic, copy)
    assert result.revision is not None and result.bytes == copy.stat().st_size
    left = sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(("backup", ".backup")))
    assert left == ["backup.db"]  # no -wal, -shm or partial file left
    with Store.open(copy, readonly=True) as st:
        assert len(st.list_runs()) == 9
    assert _dump(copy) == _dump(synthetic)
    with pytest.raises(ConfigError, match="exists; give --force"):
        backup_store(synthetic, copy)
    with pytest.raises(ConfigError, match="is the store itself"):
        backup_store(synthetic, synthetic, overwrite=True)


def test_a_backup_while_a_driver_writes_holds_whole_transactions_only(synthetic, tmp_path):
    """Writers go on during the backup; the copy has each committed transaction whole, and
    none that was not committed when it began."""
    # A transaction left open across the backup: its rows must not be in the copy.
    pending = sqlite3.connect(synthetic, timeout=30, isolation_level=None)
    pending.execute("PRAGMA journal_mode = WAL")
    pending.execute("BEGIN IMMEDIATE")
    pending.execute(
        "INSERT INTO experiment (name, config, created_at) VALUES ('pending', '{}', '2025-01-01')"
    )
    stop = threading.Event()
    committed: list[int] = []

    def writer() -> None:
        # Each transaction adds an experiment and its tag: a copy holds both or neither.
        con = sqlite3.connect(synthetic, timeout=30, isolation_level=None)
        i = 0
        while not stop.is_set() and i < 2000:
            con.execute("BEGIN IMMEDIATE")
            cur = con.execute(
                "INSERT INTO experiment (name, config, created_at) VALUES (?, '{}', '2025-01-01')",
                (f"w{i}",),
            )
            con.execute(
                "INSERT INTO experiment_tag (experiment_id, tag) VALUES (?, 'pair')",
                (cur.lastrowid,),
            )
            con.execute("COMMIT")
            committed.append(i)
            i += 1
        con.close()

    copies = []
    try:
        for n in range(3):
            copy = tmp_path / f"copy{n}.db"
            backup_store(synthetic, copy)  # not blocked by the open write transaction
            copies.append(copy)
            if n == 0:
                pending.execute("ROLLBACK")
                thread = threading.Thread(target=writer)
                thread.start()
    finally:
        stop.set()
        thread.join()
        pending.close()
    assert committed  # the writer did write meanwhile
    for copy in copies:
        con = sqlite3.connect(copy)
        try:
            assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
            names = {r[0] for r in con.execute("SELECT name FROM experiment")}
            assert "pending" not in names
            pairs = con.execute(
                "SELECT COUNT(*), COUNT(t.tag) FROM experiment AS e "
                "LEFT JOIN experiment_tag AS t ON t.experiment_id = e.id WHERE e.name LIKE 'w%'"
            ).fetchone()
            assert pairs[0] == pairs[1]  # every experiment with its tag: whole transactions
        finally:
            con.close()
    with Store.open(copies[-1], readonly=True) as st:
        assert len(st.list_runs()) == 9


def test_removal_covers_tables_of_other_revisions_through_their_foreign_keys(tmp_path):
    """The arithmetic of revision 0006 (``worker`` rows of a run) goes with its run; the
    fingerprint, shared by runs, stays."""
    from lamarckctl.store import upgrade_store

    path = tmp_path / "old.db"
    shutil.copy(Path(__file__).resolve().parents[1] / "fixtures" / "store-0006.db", path)
    upgrade_store(path)
    with Store.open(path) as st:
        assert st.owned_rows(run_ids=[1])["worker"] == 2
        removed = st.remove([1])
        assert removed["worker"] == 2 and removed["individual"] == 4
        assert st.query("SELECT COUNT(*) FROM worker").rows == ((0,),)
        assert st.query("SELECT COUNT(*) FROM fingerprint").rows == ((1,),)
        assert [r.id for r in st.list_runs()] == [2, 3]
