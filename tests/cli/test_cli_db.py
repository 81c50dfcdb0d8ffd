"""``lamarckctl db`` and ``lamarckctl query`` through the CLI: exit codes, messages, output."""

from __future__ import annotations

import csv
import io
import json
import shutil
import sqlite3
from pathlib import Path

import pytest
from store_family import build_family
from typer.testing import CliRunner

from lamarckctl.cli.main import app
from lamarckctl.store import Store, head_revision, revisions

runner = CliRunner()
FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"


@pytest.fixture(scope="module")
def family_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cli") / "family.db"
    with Store.open(path, create=True) as st:
        build_family(st)
    return path


def _one_error_line(result) -> str:  # type: ignore[no-untyped-def]
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0]


def test_db_upgrade_creates_and_reports(tmp_path: Path) -> None:
    path = tmp_path / "new.db"
    result = runner.invoke(app, ["db", "upgrade", str(path)])
    assert result.exit_code == 0, result.stderr
    assert result.stdout.strip() == (
        f"{path}: upgraded empty -> {head_revision()} (revisions {', '.join(revisions())})"
    )
    again = runner.invoke(app, ["--db", str(path), "db", "upgrade", "--json"])
    assert json.loads(again.stdout)["applied"] == []


def test_db_current_check_and_dry_run_on_an_older_store(tmp_path: Path) -> None:
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / f"store-{revisions()[0]}.db", path)
    before = path.read_bytes()
    cur = runner.invoke(app, ["--db", str(path), "db", "current", "--json"])
    assert cur.exit_code == 0 and json.loads(cur.stdout)["state"] == "older"
    chk = runner.invoke(app, ["db", "check", str(path)])
    assert chk.exit_code == 1 and "run `lamarckctl db upgrade" in chk.stdout
    dry = runner.invoke(app, ["db", "upgrade", "--dry-run", str(path)])
    assert dry.exit_code == 0 and "would upgrade" in dry.stdout
    refused = runner.invoke(app, ["--db", str(path), "query", "SELECT 1"])
    assert refused.exit_code == 1
    assert _one_error_line(refused).endswith(f"run `lamarckctl db upgrade {path}`")
    assert path.read_bytes() == before
    assert runner.invoke(app, ["db", "upgrade", str(path)]).exit_code == 0
    ok = runner.invoke(app, ["db", "check", "--integrity", str(path)])
    assert ok.exit_code == 0 and ok.stdout.strip() == f"{path}: ok"


def test_db_commands_on_a_file_that_is_not_a_store(tmp_path: Path) -> None:
    path = tmp_path / "notes.txt"
    path.write_text("not a database at all\n" * 100)
    for args in (["db", "current", str(path)], ["db", "upgrade", str(path)]):
        result = runner.invoke(app, args)
        assert result.exit_code == 1
        assert _one_error_line(result) == (
            f"error: {path} is not a lamarckctl store (not a SQLite database)"
        )


def test_query_table_json_csv_and_params(family_db: Path) -> None:
    sql = "SELECT id, origin, fitness FROM individual WHERE run_id = :run AND fitness > :f"
    args = ["--db", str(family_db), "query", sql, "-p", "run=1", "--param", "f=2.0"]
    table = runner.invoke(app, args)
    assert table.exit_code == 0, table.stderr
    assert "origin" in table.stdout and "crossover" in table.stdout
    assert table.stderr.strip() == "2 rows"
    rows = json.loads(runner.invoke(app, [*args, "--json"]).stdout)
    assert rows == [
        {"id": 5, "origin": "mutation", "fitness": 2.5},
        {"id": 8, "origin": "crossover", "fitness": 3.0},
    ]
    text = runner.invoke(app, [*args, "--csv"]).stdout
    assert list(csv.reader(io.StringIO(text))) == [
        ["id", "origin", "fitness"],
        ["5", "mutation", "2.5"],
        ["8", "crossover", "3.0"],
    ]


def test_query_shows_blobs_by_size_and_brackets_verbatim(family_db: Path) -> None:
    sql = "SELECT genotype, params FROM individual JOIN best_params ON individual_id = id LIMIT 1"
    res = runner.invoke(app, ["--db", str(family_db), "query", sql, "--json"])
    row = json.loads(res.stdout)[0]
    assert row["params"] == "<blob 48 bytes>" and row["genotype"].startswith('{"children":[')
    table = runner.invoke(app, ["--db", str(family_db), "query", sql])
    assert '"children":[' in table.stdout.replace("\n", "").replace("│", "").replace(" ", "")


def test_query_refuses_writes_and_leaves_the_file_unchanged(family_db: Path) -> None:
    before = family_db.read_bytes()
    for sql in ("DELETE FROM individual", "UPDATE run SET status = 'done'", "VACUUM"):
        result = runner.invoke(app, ["--db", str(family_db), "query", sql])
        assert result.exit_code == 2
        assert "queries are read-only" in _one_error_line(result)
    assert family_db.read_bytes() == before
    con = sqlite3.connect(family_db)
    assert con.execute("SELECT count(*) FROM individual").fetchone()[0] == 20
    con.close()


def test_query_input_errors(family_db: Path) -> None:
    db = ["--db", str(family_db), "query"]
    both = runner.invoke(app, [*db, "SELECT 1", "--json", "--csv"])
    assert both.exit_code == 2 and "at most one of --json and --csv" in both.stderr
    bad = runner.invoke(app, [*db, "SELECT :x", "--param", "x"])
    assert bad.exit_code == 2 and "expected name=value" in _one_error_line(bad)
    missing = runner.invoke(app, [*db, "SELECT :x"])
    assert missing.exit_code == 2 and "parameters" in _one_error_line(missing)
    dup = runner.invoke(app, [*db, "SELECT 1 AS a, 2 AS a", "--json"])
    assert dup.exit_code == 2 and "alias them with AS" in dup.stderr
    typed = runner.invoke(
        app, [*db, "SELECT :a AS a, :b AS b", "-p", "a=str:007", "-p", "b=null", "--json"]
    )
    assert json.loads(typed.stdout) == [{"a": "007", "b": None}]
    nostore = runner.invoke(app, ["--db", str(family_db.parent / "nope.db"), "query", "SELECT 1"])
    assert nostore.exit_code == 2 and "no store at" in _one_error_line(nostore)


def test_db_current_shows_the_size_and_db_vacuum_reclaims(tmp_path: Path) -> None:
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / "store-0002.db", path)
    res = runner.invoke(app, ["db", "current", str(path)])
    assert res.exit_code == 0
    assert "free pages (auto-vacuum none; `lamarckctl db vacuum` gives them back)" in res.output
    res = runner.invoke(app, ["db", "vacuum", str(path)])
    assert res.exit_code == 0 and "(auto-vacuum incremental)" in res.output
    res = runner.invoke(app, ["db", "vacuum", str(tmp_path / "none.db")])
    assert res.exit_code == 1 and "no store at" in res.output


READS = {
    "SELECT * FROM json_each('[1,2]')": [[0, 1], [1, 2]],
    "SELECT name FROM pragma_table_info('run') WHERE name = 'seed'": [["seed"]],
    "SELECT COUNT(*) > 0 FROM json_tree((SELECT genotype FROM individual LIMIT 1))": [[1]],
    "WITH t(x) AS (SELECT 2) SELECT x * 3 FROM t": [[6]],
    "WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c WHERE x < 3) "
    "SELECT SUM(x) FROM c": [[6]],
    "SELECT COUNT(*) > 0 FROM pragma_index_list('individual')": [[1]],
    "SELECT * FROM pragma_user_version": [[0]],
}


@pytest.mark.parametrize("sql", list(READS))
def test_query_runs_every_read(family_db: Path, sql: str) -> None:
    # Table-valued and JSON functions, pragma_* functions and CTEs were refused as writes
    # ("update on sqlite_master") before.
    before = family_db.read_bytes()
    res = runner.invoke(app, ["--db", str(family_db), "query", sql, "--json"])
    assert res.exit_code == 0, res.output
    rows = [list(r.values()) for r in json.loads(res.stdout)]
    expected = READS[sql]
    assert [r[: len(expected[0])] for r in rows] == expected
    assert family_db.read_bytes() == before


def test_query_explains_a_read(family_db: Path) -> None:
    sql = "EXPLAIN QUERY PLAN SELECT * FROM run"
    plan = runner.invoke(app, ["--db", str(family_db), "query", sql, "--json"])
    assert plan.exit_code == 0, plan.output
    assert any("run" in row["detail"] for row in json.loads(plan.stdout))
    code = runner.invoke(app, ["--db", str(family_db), "query", "EXPLAIN SELECT 1", "--json"])
    assert code.exit_code == 0 and any(r["opcode"] == "Halt" for r in json.loads(code.stdout))


@pytest.mark.parametrize(
    ("sql", "what"),
    [
        ("PRAGMA user_version = 3", "pragma user_version = 3"),
        ("SELECT * FROM pragma_optimize", "pragma optimize"),
        ("EXPLAIN DELETE FROM run", "delete on run"),
        ("WITH x AS (SELECT 1) INSERT INTO experiment (name) SELECT 'e' FROM x", "insert"),
        ("ATTACH DATABASE ':memory:' AS other", "attach"),
        ("PRAGMA writable_schema = ON", "pragma writable_schema"),
    ],
)
def test_query_still_refuses_every_write(family_db: Path, sql: str, what: str) -> None:
    before = family_db.read_bytes()
    res = runner.invoke(app, ["--db", str(family_db), "query", sql])
    assert res.exit_code == 2
    line = _one_error_line(res)
    assert "queries are read-only" in line and what in line, line
    assert family_db.read_bytes() == before
    # SQLite itself refuses this one before the authorizer is asked.
    res = runner.invoke(app, ["--db", str(family_db), "query", "UPDATE sqlite_master SET sql = ''"])
    assert res.exit_code == 2 and "sqlite_master may not be modified" in _one_error_line(res)


def test_query_suggests_the_table_meant(family_db: Path) -> None:
    res = runner.invoke(app, ["--db", str(family_db), "query", "SELECT * FROM runs"])
    assert res.exit_code == 2
    assert "no such table: runs; did you mean `run`?" in _one_error_line(res)
    res = runner.invoke(app, ["--db", str(family_db), "query", "SELECT * FROM generation_stat"])
    assert "did you mean `generation_stats`?" in _one_error_line(res)
    res = runner.invoke(app, ["--db", str(family_db), "query", "SELECT * FROM zzzz"])
    assert "did you mean" not in res.stderr and "docs/store.md" in _one_error_line(res)
