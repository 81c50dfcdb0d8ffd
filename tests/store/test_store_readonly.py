"""Read-only opens of a store file: nothing left behind, the live log honoured, a late writer seen.

Being root lets a process write a file whatever its permission bits, so "SQLite created nothing"
is checked directly (the directory listing, the bytes and the mtime) rather than by permissions.
The CLI test ``tests/cli/test_cli_readonly.py`` runs every read command on a copy whose file and
directory are really read-only.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from lamarckctl.errors import StoreError
from lamarckctl.store import Store
from lamarckctl.store.schema import check_read, make_engine, read_at_rest, resolve, wal_path


def _state(directory: Path) -> dict[str, tuple[str, int]]:
    """Every file of ``directory``: its digest and mtime (ns)."""
    return {
        p.name: (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns)
        for p in sorted(directory.iterdir())
    }


@pytest.fixture
def at_rest(tmp_path: Path) -> Path:
    """A store with one experiment, closed (in WAL mode, without a -wal file)."""
    path = tmp_path / "store.db"
    with Store.open(path, create=True) as st:
        st.create_experiment("one", {"evolution": {"generations": 1}})
    assert not wal_path(path).exists()
    return path


def test_reading_a_store_at_rest_creates_no_file_and_changes_no_byte(at_rest: Path):
    before = _state(at_rest.parent)
    assert read_at_rest(at_rest)
    with Store.open(at_rest, readonly=True) as st:
        assert [e.name for e in st.list_experiments()] == ["one"]
        assert st.query("SELECT COUNT(*) AS n FROM run").rows == ((0,),)
        assert _state(at_rest.parent) == before  # no -wal, no -shm while it is open
    assert _state(at_rest.parent) == before


def test_a_store_being_written_is_read_through_its_log(at_rest: Path):
    with Store.open(at_rest) as writer:
        # Keep the log: this commit stays in the -wal file, not in the store file yet.
        writer.query("SELECT 1")
        writer.create_experiment("two", {"evolution": {"generations": 1}})
        assert wal_path(at_rest).exists()
        assert not read_at_rest(at_rest)
        with Store.open(at_rest, readonly=True) as reader:
            assert [e.name for e in reader.list_experiments()] == ["one", "two"]


def test_a_reader_that_stays_open_follows_a_driver_that_starts_writing(at_rest: Path):
    with Store.open(at_rest, readonly=True) as reader:
        assert len(reader.list_experiments()) == 1  # read as a file at rest
        with Store.open(at_rest) as writer:
            writer.create_experiment("two", {"evolution": {"generations": 1}})
            assert wal_path(at_rest).exists()
            # The next read goes through the log, where the new commit still is.
            assert [e.name for e in reader.list_experiments()] == ["one", "two"]
        assert [e.name for e in reader.list_experiments()] == ["one", "two"]


def test_a_read_at_rest_during_which_the_file_changed_is_refused(at_rest: Path):
    engine = make_engine(resolve(at_rest), readonly=True)
    try:
        with engine.connect() as conn:
            conn.exec_driver_sql("SELECT COUNT(*) FROM experiment").fetchall()
            check_read(conn, "the store")  # nothing happened meanwhile
            # A driver starts, commits, and folds its log into the file (here: on close).
            with Store.open(at_rest) as writer:
                writer.create_experiment("two", {"evolution": {"generations": 1}})
            with pytest.raises(StoreError, match="changed while it was being read"):
                check_read(conn, "the store")
    finally:
        engine.dispose()


def test_a_log_without_its_index_on_a_read_only_directory_is_explained(
    at_rest: Path, tmp_path: Path, read_only
):
    copy = tmp_path / "copy"
    copy.mkdir()
    with Store.open(at_rest) as writer:
        writer.create_experiment("two", {"evolution": {"generations": 1}})
        # A store copied while a driver writes it: the file and its log, not the log's index.
        for name in (at_rest.name, wal_path(at_rest).name):
            (copy / name).write_bytes((at_rest.parent / name).read_bytes())
    if not read_only(copy):
        pytest.skip("cannot make a directory read-only here (root without chattr)")
    with pytest.raises(StoreError, match="write-ahead log store.db-wal cannot be read here"):
        Store.open(copy / at_rest.name, readonly=True)


# -- the quick path of `lamarckctl query`: the same answers as Store.open + Store.query -----------
def _both(path: Path, sql: str):
    """(result or error message) of query_file and of Store.open(readonly) + Store.query."""
    from lamarckctl.store.quick import query_file

    out = []
    for way in ("quick", "store"):
        try:
            if way == "quick":
                res = query_file(path, sql)
            else:
                with Store.open(path, readonly=True) as st:
                    res = st.query(sql)
            out.append((res.columns, res.rows))
        except StoreError as exc:
            out.append((type(exc).__name__, str(exc)))
    return out


def test_the_quick_query_answers_as_the_store_does(at_rest: Path, tmp_path: Path):
    import shutil
    import sqlite3

    cases = {"at rest": at_rest}
    old = tmp_path / "old.db"
    shutil.copy(Path(__file__).resolve().parents[1] / "fixtures" / "store-0002.db", old)
    cases["older revision"] = old
    other = tmp_path / "other.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE t (x)")
    con.close()
    cases["not a store"] = other
    empty = tmp_path / "empty.db"
    sqlite3.connect(empty).close()
    cases["empty"] = empty
    text = tmp_path / "text.db"
    text.write_text("not a database at all, but long enough to have a header" * 4)
    cases["not sqlite"] = text
    cases["missing"] = tmp_path / "missing.db"
    cases["directory"] = tmp_path
    for sql in ("SELECT name FROM experiment", "DELETE FROM run", "SELECT * FROM runs"):
        for what, path in cases.items():
            quick, store = _both(path, sql)
            assert quick == store, (what, sql)
    assert _both(at_rest, "SELECT name FROM experiment")[0] == (("name",), (("one",),))
    # A store being written: the quick read goes through the log too, and leaves it alone.
    with Store.open(at_rest) as writer:
        writer.query("SELECT 1")
        writer.create_experiment("two", {"evolution": {"generations": 1}})
        quick, store = _both(at_rest, "SELECT name FROM experiment ORDER BY id")
        assert quick == store == (("name",), (("one",), ("two",)))
