"""Schema revisions: upgrades from empty and from every earlier revision, and refusals."""

from __future__ import annotations

import importlib.util
import json
import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from lamarckctl.conditions import INHERITANCES
from lamarckctl.config import config_from_json, config_from_mapping
from lamarckctl.errors import SchemaVersionError, StoreError
from lamarckctl.store import (
    Store,
    check_store,
    current_revision,
    head_revision,
    revisions,
    upgrade_store,
)
from lamarckctl.store.schema import VERSION_TABLE

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"


def _fixture_module():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location(
        "make_store_fixtures", FIXTURES / "make_store_fixtures.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _dump(path: Path, columns: dict[str, list[str]] | None = None) -> dict[str, list[tuple]]:
    """Every row of every table (version table aside), in a stable order.

    ``columns`` restricts tables to the named columns (those an older revision had).
    """
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        tables = [
            r[0]
            for r in con.execute(
                "SELECT name FROM sqlite_master WHERE type = 'table' AND name != ? "
                "AND name NOT LIKE 'sqlite_%' ORDER BY name",
                (VERSION_TABLE,),
            )
        ]
        out = {}
        for t in tables:
            names = (columns or {}).get(t) or _columns(con, t)
            out[t] = sorted(con.execute(f"SELECT {', '.join(names)} FROM {t}").fetchall(), key=repr)
        return out
    finally:
        con.close()


def _columns(con: sqlite3.Connection, table: str) -> list[str]:
    return [r[1] for r in con.execute(f"PRAGMA table_info({table})")]


def _all_columns(path: Path) -> dict[str, list[str]]:
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        names = [r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
        return {t: _columns(con, t) for t in names}
    finally:
        con.close()


def _snapshot(path: Path) -> tuple[bytes, int, set[str]]:
    return path.read_bytes(), path.stat().st_mtime_ns, {p.name for p in path.parent.iterdir()}


def test_there_are_at_least_two_revisions_and_a_fixture_for_each_earlier_one() -> None:
    revs = revisions()
    assert len(revs) >= 2 and revs[-1] == head_revision()
    missing = [r for r in revs[:-1] if not (FIXTURES / f"store-{r}.db").is_file()]
    assert missing == [], "run tests/fixtures/make_store_fixtures.py for these revisions"


def test_upgrade_from_nothing_reaches_head_and_matches_the_models(tmp_path: Path) -> None:
    path = tmp_path / "new.db"
    result = upgrade_store(path)
    assert (result.before, result.after, result.applied) == (
        None,
        head_revision(),
        tuple(revisions()),
    )
    assert current_revision(path).state == "current"
    assert check_store(path, integrity=True) == []
    again = upgrade_store(path)
    assert again.applied == ()


def test_check_reports_a_schema_that_drifted(tmp_path: Path) -> None:
    path = tmp_path / "s.db"
    upgrade_store(path)
    con = sqlite3.connect(path)
    con.execute("ALTER TABLE run ADD COLUMN colour TEXT")
    con.execute("DROP INDEX ix_parent_link_parent_id")
    con.commit()
    con.close()
    problems = check_store(path)
    assert f"schema differs from revision {head_revision()}: remove_column run colour" in problems
    assert any("add_index ix_parent_link_parent_id" in p for p in problems), problems


def test_upgrade_of_an_empty_database_file(tmp_path: Path) -> None:
    path = tmp_path / "empty.db"
    path.write_bytes(b"")
    assert current_revision(path).state == "empty"
    with pytest.raises(StoreError, match="empty database, not a lamarckctl store"):
        Store.open(path)
    upgrade_store(path)
    with Store.open(path) as st:
        assert st.list_experiments() == []


@pytest.mark.parametrize("revision", revisions()[:-1])
def test_every_earlier_revision_upgrades_to_head_with_data_intact(
    revision: str, tmp_path: Path
) -> None:
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / f"store-{revision}.db", path)
    before = _dump(path)
    old_columns = _all_columns(path)
    assert current_revision(path).revision == revision
    dry = upgrade_store(path, dry_run=True)
    assert dry.applied == tuple(revisions()[revisions().index(revision) + 1 :])
    assert _dump(path) == before and current_revision(path).revision == revision
    upgrade_store(path)
    assert current_revision(path).state == "current"
    assert check_store(path) == []
    after = _dump(path, old_columns)  # columns added since (cma_state.cov_error) aside
    # Every old row unchanged, but for the rule older stores ran under, now written out (0003),
    # and the parameters of the inheritance modes, written out with their defaults (0005).
    configs = [json.loads(row[2]) for row in after["experiment"]]
    written_out = revision < "0003"
    assert [c["evolution"]["nonviable"] for c in configs] == ["zero" if written_out else "last"]
    assert [c["inheritance"] for c in configs] == [{"threshold": 0.3, "scale": 0.43}]
    for c, old_row in zip(configs, before["experiment"], strict=True):
        if written_out:
            del c["evolution"]["nonviable"]
        if revision < "0005":
            del c["inheritance"]
        assert c == json.loads(old_row[2])
    # Tables added since start empty (0006: fingerprint, worker, the old runs' arithmetic being
    # unknown; 0007: the tags).
    new = {t for t in after if t not in before}
    assert {"experiment_tag", "run_tag"} <= new
    assert all(after[t] == [] for t in new)
    strip = {t: rows for t, rows in after.items() if t != "experiment" and t in before}
    assert strip == {t: rows for t, rows in before.items() if t != "experiment"}
    assert [r[:2] + r[3:] for r in after["experiment"]] == [
        r[:2] + r[3:] for r in before["experiment"]
    ]
    mod = _fixture_module()
    with Store.open(path, readonly=True) as st:
        run = st.get_run(1)
        assert (run.seed, run.current_generation, run.driver_host) == (3, 1, "node1")
        for iid in (1, 2, 3):
            back, want = st.get_cma_state(iid), mod.fixture_state(iid)
            assert back is not None and np.array_equal(back.mean, want.mean)
            assert np.abs(back.cov - want.cov).max() < 1e-12 and back.rng_state == want.rng_state
            start = st.get_cma_state(iid, "start")
            if revision >= "0003":  # start states, stored whole by the codecs of then
                ref = mod.fixture_start_state(iid)
                assert start is not None and np.array_equal(start.mean, ref.mean)
                assert np.abs(start.cov - ref.cov).max() < 1e-12
            else:
                assert start is None
        codecs = st.query("SELECT DISTINCT cov_codec, cov_error IS NULL FROM cma_state").rows
        if revision < "0004":  # rows written before 0004 keep their codecs, with no error
            assert set(codecs) == {("triu-delta-f32-zlib", 1), ("dense-f64", 1)}
        else:  # from 0004 on identity starts are not stored, and every row has its error
            assert set(codecs) == {("triu-delta-f32-zlib", 0), ("dense-f64", 0), ("identity", 0)}
        assert np.array_equal(st.best_params(3), np.arange(4.0) * 3)
        assert [e.individual_id for e in st.population(1)] == [3, 2]
        # The views of later revisions work on the old data.
        assert st.query("SELECT ancestor, depth FROM lineage WHERE child = 4").rows == (
            (1, 2),
            (3, 1),
        )
        stats = st.generation_stats(1)
        assert [round(s.mean_fitness, 6) for s in stats] == [1.0, 1.35]
        assert stats[1].mean_parent_distance == pytest.approx((0.5657 + 0.2828) / 2)


@pytest.mark.parametrize("revision", revisions()[:-1])
def test_an_upgraded_store_takes_every_inheritance_and_refuses_others(
    revision: str, tmp_path: Path
) -> None:
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / f"store-{revision}.db", path)
    upgrade_store(path)
    con = sqlite3.connect(path)
    try:
        width = {r[1]: r[2] for r in con.execute("PRAGMA table_info(run)")}["inheritance"]
        assert width == "VARCHAR(16)"
        with pytest.raises(sqlite3.IntegrityError, match="CHECK constraint failed"):
            con.execute(
                "INSERT INTO run (experiment_id, inheritance, novelty, seed, status, created_at) "
                "VALUES (1, 'baldwin', 0, 99, 'created', '2025-01-01')"
            )
        # The constraints of revision 0001 beside it survive the copy of the table.
        with pytest.raises(sqlite3.IntegrityError, match="CHECK constraint failed"):
            con.execute(
                "INSERT INTO run (experiment_id, inheritance, novelty, seed, status, created_at) "
                "VALUES (1, 'lamarck', 0, 99, 'asleep', '2025-01-01')"
            )
        with pytest.raises(sqlite3.IntegrityError, match="UNIQUE constraint failed"):
            con.execute(
                "INSERT INTO run (experiment_id, inheritance, novelty, seed, status, created_at) "
                "VALUES (1, 'lamarck', 1, 3, 'created', '2025-01-01')"
            )
    finally:
        con.close()
    with Store.open(path) as st:
        made = [st.create_run(1, inh, True, 50).inheritance.value for inh in INHERITANCES]
        assert made == list(INHERITANCES)
        assert [r.id for r in st.list_runs(1)][:1] == [1]  # the old run keeps its id
        assert st.get_experiment("fixture").config["inheritance"] == {
            "threshold": 0.3,
            "scale": 0.43,
        }


def test_an_older_store_is_refused_untouched(tmp_path: Path) -> None:
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / f"store-{revisions()[0]}.db", path)
    snap = _snapshot(path)
    with pytest.raises(SchemaVersionError) as exc:
        Store.open(path)
    assert str(exc.value) == (
        f"store {path} has schema revision {revisions()[0]}, this lamarckctl needs "
        f"{head_revision()}: run `lamarckctl db upgrade {path}`"
    )
    with pytest.raises(SchemaVersionError, match="db upgrade"):
        Store.open(path, create=True)
    assert _snapshot(path) == snap


def _newer(tmp_path: Path) -> Path:
    path = tmp_path / "newer.db"
    shutil.copy(FIXTURES / f"store-{revisions()[0]}.db", path)
    con = sqlite3.connect(path)
    con.execute(f"UPDATE {VERSION_TABLE} SET version_num = '9999'")
    con.commit()
    con.close()
    return path


def test_a_newer_store_is_refused_untouched(tmp_path: Path) -> None:
    path = _newer(tmp_path)
    snap = _snapshot(path)
    expected = "this store was written by a newer lamarckctl (revision 9999)"
    with pytest.raises(SchemaVersionError, match=expected.replace("(", r"\(").replace(")", r"\)")):
        Store.open(path)
    with pytest.raises(SchemaVersionError, match="newer lamarckctl"):
        Store.open(path, readonly=True)
    with pytest.raises(SchemaVersionError, match="newer lamarckctl"):
        upgrade_store(path)
    assert current_revision(path).state == "newer"
    assert "newer lamarckctl" in check_store(path)[0]
    assert _snapshot(path) == snap


def test_non_store_files_get_one_line_errors(tmp_path: Path) -> None:
    text = tmp_path / "notes.txt"
    text.write_text("hello, this is not a database\n" * 40)
    foreign = tmp_path / "foreign.db"
    con = sqlite3.connect(foreign)
    con.execute("CREATE TABLE birds (name TEXT)")
    con.commit()
    con.close()
    cases = {
        text: "is not a lamarckctl store (not a SQLite database)",
        foreign: "is not a lamarckctl store: it has tables (birds) but no",
        tmp_path / "missing.db": "no store at",
        tmp_path: "is a directory",
    }
    for path, msg in cases.items():
        for call in (Store.open, current_revision, upgrade_store):
            if call is upgrade_store and path.name == "missing.db":
                continue  # upgrading a missing file creates a store
            with pytest.raises(StoreError) as exc:
                call(path)
            assert msg in str(exc.value) and "\n" not in str(exc.value)
    assert foreign.exists() and not (tmp_path / "missing.db").exists()


def test_a_corrupt_store_gets_a_one_line_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.db"
    shutil.copy(FIXTURES / f"store-{revisions()[0]}.db", path)
    data = bytearray(path.read_bytes())
    # Overwrite the schema page (page 1 after the 100-byte header) with noise.
    data[100:4096] = bytes((i * 37) % 251 for i in range(3996))
    path.write_bytes(bytes(data))
    with pytest.raises(StoreError) as exc:
        Store.open(path)
    assert str(exc.value) == (
        f"{path} is corrupt (database disk image is malformed); restore it from a backup"
    )


def test_an_experiment_stored_before_the_nonviable_rule_keeps_the_literal_rule(
    tmp_path: Path,
) -> None:
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / "store-0002.db", path)
    upgrade_store(path)
    with Store.open(path) as st:
        old = config_from_json(st.get_experiment("fixture").config)
        assert old.evolution.nonviable == "zero"  # it ran with 0 competing as a number
        new = st.create_experiment("new", config_from_mapping({}, "test").to_dict())
        assert config_from_json(new.config).evolution.nonviable == "last"


@pytest.mark.parametrize("revision", revisions()[:-1])
def test_an_upgraded_store_has_no_notes_tags_or_extensions_and_takes_them(
    revision: str, tmp_path: Path
) -> None:
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / f"store-{revision}.db", path)
    upgrade_store(path)
    with Store.open(path) as st:
        exp = st.get_experiment("fixture")
        runs = st.list_runs(exp.id)
        assert (exp.note, exp.tags) == (None, ())
        assert [(r.note, r.tags, r.generations) for r in runs] == [(None, (), None)] * len(runs)
        st.set_experiment_note(exp.id, "kept before 0007")
        assert st.tag_experiment(exp.id, add=["old", "fixture"]) == ("fixture", "old")
        assert st.tag_run(1, add=["first"]) == ("first",)
        st.set_run_note(1, "interrupted on node1")
        st.extend_run(1, 9, experiment_generations=2)
    with Store.open(path, readonly=True) as st:
        exp = st.get_experiment("fixture")
        run = st.get_run(1)
        assert (exp.note, exp.tags) == ("kept before 0007", ("fixture", "old"))
        assert (run.note, run.tags, run.generations) == ("interrupted on node1", ("first",), 9)
        assert run.current_generation == 1 and run.seed == 3  # nothing else moved
        assert st.query("SELECT tag FROM run_tag WHERE run_id = 1").rows == (("first",),)


def test_the_revisions_read_from_the_scripts_are_alembics() -> None:
    # Opening a store reads the head from the scripts' revision lines, without alembic.
    from alembic.script import ScriptDirectory

    from lamarckctl.store.schema import alembic_config, head_revision, revisions

    script = ScriptDirectory.from_config(alembic_config())
    assert head_revision() == script.get_current_head()
    assert revisions() == [s.revision for s in reversed(list(script.walk_revisions()))]


def test_opening_a_store_to_read_it_imports_no_alembic(tmp_path) -> None:
    import subprocess
    import sys

    path = tmp_path / "s.db"
    with Store.open(path, create=True) as st:
        st.create_experiment("e", {})
    code = (
        "import sys\n"
        "from lamarckctl.store import Store\n"
        f"with Store.open({str(path)!r}, readonly=True) as s:\n"
        "    s.list_experiments()\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('alembic', 'cmaes', 'scipy')))"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "[]"
