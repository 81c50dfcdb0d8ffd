"""``lamarckctl export``: every row of the experiment's tables, exact values, both formats,
condition columns, typed times, one folder per experiment."""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys
from datetime import datetime
from pathlib import Path

import pytest
from typer.testing import CliRunner

from lamarckctl.analysis.data import CONDITION_COLUMNS, DEFAULT_TABLES
from lamarckctl.analysis.export import experiment_folder
from lamarckctl.cli.main import app
from lamarckctl.store.api import Store

runner = CliRunner()
SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"


def _export(store_truth, *args):
    return runner.invoke(app, ["--db", str(store_truth.path), "export", *args])


def _csv(path):
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_csv_export_writes_every_row_of_the_main_tables(store_truth, tmp_path):
    res = _export(store_truth, "-o", str(tmp_path))
    assert res.exit_code == 0, res.output
    folder = tmp_path / "synthetic"
    written = [str(folder / f"{t}.csv") for t in DEFAULT_TABLES] + [str(folder / "manifest.json")]
    assert res.stdout.split() == written
    tmp_path = folder
    with Store.open(store_truth.path, readonly=True) as store:
        counts = store.count_rows()
    for table in ("experiment", "run", "individual", "parent_link", "population"):
        assert len(_csv(tmp_path / f"{table}.csv")) == counts[table]  # the store has one experiment
    runs = _csv(tmp_path / "run.csv")
    assert {r["novelty"] for r in runs} == {"True", "False"}
    assert {r["status"] for r in runs} == {"done", "interrupted"}


def test_csv_floats_are_exact(store_truth, tmp_path):
    _export(store_truth, "-o", str(tmp_path), "--tables", "individual")
    rows = {int(r["id"]): r for r in _csv(tmp_path / "synthetic" / "individual.csv")}
    for iid, _run, _gen, initial, fitness, _dist in store_truth.offspring:
        assert float(rows[iid]["initial_fitness"]) == initial
        assert float(rows[iid]["fitness"]) == fitness
    nonviable = [r for r in rows.values() if r["viable"] == "False"]
    assert nonviable and all(r["initial_fitness"] == "" for r in nonviable)  # NULL is empty


def test_parent_links_carry_the_donor_distance(store_truth, tmp_path):
    _export(store_truth, "-o", str(tmp_path), "--tables", "parent_link")
    links = {int(r["child_id"]): r for r in _csv(tmp_path / "synthetic" / "parent_link.csv")}
    for iid, *_, dist in store_truth.offspring:
        assert links[iid]["donor"] == "True"
        assert float(links[iid]["descriptor_distance"]) == dist


def test_parquet_export_round_trips(store_truth, tmp_path):
    # pyarrow is a dev dependency: the Parquet columns' types are what this test is about.
    import pyarrow.parquet as pq

    res = _export(store_truth, "-o", str(tmp_path), "-f", "parquet", "--tables", "run,individual")
    assert res.exit_code == 0, res.output
    runs = pq.read_table(tmp_path / "synthetic" / "run.parquet")
    assert runs.num_rows == 9
    assert str(runs.schema.field("novelty").type) == "bool"
    ind = pq.read_table(tmp_path / "synthetic" / "individual.parquet").to_pydict()
    by_id = dict(zip(ind["id"], ind["fitness"], strict=True))
    iid, *_, fitness, _ = store_truth.offspring[0]
    assert by_id[iid] == fitness


def _stored_times(path, sql):
    with Store.open(path, readonly=True) as st:
        return st.query(sql).rows


def test_times_are_typed_utc_timestamps_in_parquet_and_iso_8601_in_csv(store_truth, tmp_path):
    import pyarrow.parquet as pq

    _export(store_truth, "-o", str(tmp_path / "p"), "-f", "parquet", "--tables", "run,individual")
    _export(store_truth, "-o", str(tmp_path / "c"), "--tables", "run")
    runs = pq.read_table(tmp_path / "p" / "synthetic" / "run.parquet")
    for column in ("created_at", "started_at", "finished_at", "heartbeat_at"):
        assert str(runs.schema.field(column).type) == "timestamp[us, tz=UTC]", column
    ind = pq.read_table(tmp_path / "p" / "synthetic" / "individual.parquet")
    assert str(ind.schema.field("created_at").type) == "timestamp[us, tz=UTC]"
    stored = dict(_stored_times(store_truth.path, "SELECT id, created_at FROM run"))
    parquet = dict(zip(runs["id"].to_pylist(), runs["created_at"].to_pylist(), strict=True))
    text = {int(r["id"]): r for r in _csv(tmp_path / "c" / "synthetic" / "run.csv")}
    for run_id, when in stored.items():
        want = datetime.fromisoformat(when)  # stored naive, in UTC
        assert parquet[run_id].utcoffset().total_seconds() == 0
        assert parquet[run_id].replace(tzinfo=None) == want
        # CSV: ISO 8601 with the UTC offset, parsed back to the same instant
        assert text[run_id]["created_at"].endswith("+00:00") and "T" in text[run_id]["created_at"]
        assert datetime.fromisoformat(text[run_id]["created_at"]).replace(tzinfo=None) == want
        assert text[run_id]["started_at"] == ""  # never started: NULL is empty


def test_exported_rows_carry_their_runs_condition(store_truth, tmp_path):
    _export(
        store_truth, "-o", str(tmp_path), "--tables", "run,individual,population,generation_stats"
    )
    folder = tmp_path / "synthetic"
    runs = {r["id"]: r for r in _csv(folder / "run.csv")}
    for table in ("individual", "population", "generation_stats"):
        rows = _csv(folder / f"{table}.csv")
        assert rows and set(CONDITION_COLUMNS) <= set(rows[0]), table
        for row in rows:
            run = runs[row["run_id"]]
            novelty = run["novelty"] == "True"
            assert row["experiment"] == "synthetic"
            assert row["inheritance"] == run["inheritance"] and row["seed"] == run["seed"]
            assert row["objective"] == ("novelty" if novelty else "locomotion")
            assert (
                row["condition"] == f"{run['inheritance']},{'novelty' if novelty else 'no-novelty'}"
            )
    per_condition = {}
    for row in _csv(folder / "individual.csv"):
        per_condition.setdefault(row["condition"], set()).add(row["run_id"])
    for label, run_ids in store_truth.run_ids.items():
        assert {str(r) for r in run_ids} <= per_condition[label]


def test_a_second_experiments_export_into_the_same_folder_never_collides(store_truth, tmp_path):
    from synthetic_store import build_store

    path = tmp_path / "two.db"
    shutil.copy(store_truth.path, path)
    build_store(path, name="my study", runs=1, seed=3)
    out = tmp_path / "tables"
    first = runner.invoke(app, ["--db", str(path), "export", "-o", str(out), "-e", "synthetic"])
    second = runner.invoke(app, ["--db", str(path), "export", "-o", str(out), "-e", "my study"])
    assert first.exit_code == 0 and second.exit_code == 0, second.output
    assert sorted(p.name for p in out.iterdir()) == ["my_study-2", "synthetic"]
    assert {r["name"] for r in _csv(out / "my_study-2" / "experiment.csv")} == {"my study"}
    assert {r["name"] for r in _csv(out / "synthetic" / "experiment.csv")} == {"synthetic"}
    again = runner.invoke(app, ["--db", str(path), "export", "-o", str(out), "--all", "--force"])
    assert again.exit_code == 0, again.output
    assert len(again.stdout.split()) == 2 * (len(DEFAULT_TABLES) + 1)  # each with its manifest


@pytest.mark.parametrize(
    ("name", "folder"),
    [("paper", "paper"), ("budget-16.v2", "budget-16.v2"), ("my study", "my_study-4"),
     ("a/b", "a_b-4"), (".hidden", "hidden-4"), ("é", "_-4")],
)  # fmt: skip
def test_an_experiment_folder_is_a_safe_file_name(name, folder):
    assert experiment_folder(name, 4) == folder


def test_the_pandas_example_of_the_docs_runs_on_an_export(store_truth, tmp_path):
    pytest.importorskip("pandas")  # the analysis extra; make demo installs it
    res = _export(store_truth, "-o", str(tmp_path), "-f", "parquet")
    assert res.exit_code == 0, res.output
    done = subprocess.run(
        [sys.executable, str(SCRIPTS / "frames.py"), str(tmp_path / "synthetic")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    for label in store_truth.run_ids:
        assert any(line.startswith(label) for line in lines), label
    assert "+00:00" in done.stdout  # created_at came back a UTC timestamp
    docs = (Path(__file__).resolve().parents[2] / "docs" / "analysis.md").read_text()
    script = (SCRIPTS / "frames.py").read_text()
    after = script.split("\ntables = ", 1)[1].split("\n", 1)[1].strip()
    assert after in docs  # the docs show the script's analysis as it runs here


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["-f", "xlsx"], "error: --format 'xlsx' is unknown; use one of csv, parquet"),
        (["--tables", "run,cma_state"], "error: --tables: 'cma_state' is not a table"),
    ],
)
def test_export_rejects_bad_options(store_truth, tmp_path, args, message):
    res = _export(store_truth, "-o", str(tmp_path), *args)
    assert res.exit_code == 2 and res.stderr.startswith(message)


def test_the_manifest_records_each_files_rows_and_digest(store_truth, tmp_path):
    import hashlib
    import json

    assert _export(store_truth, "-o", str(tmp_path)).exit_code == 0
    folder = tmp_path / "synthetic"
    files = json.loads((folder / "manifest.json").read_text())["files"]
    assert sorted(files) == sorted(f"{t}.csv" for t in DEFAULT_TABLES)
    for name, entry in files.items():
        assert entry["rows"] == len(_csv(folder / name))
        text = (folder / name).read_bytes().replace(b"\r\n", b"\n")  # line ends aside
        assert entry["sha256"] == hashlib.sha256(text).hexdigest()
    # a second export of fewer tables (with --force) leaves no manifest of the first one's
    res = _export(store_truth, "-o", str(tmp_path), "--tables", "run", "--force")
    assert res.exit_code == 0, res.output
    assert list(json.loads((folder / "manifest.json").read_text())["files"]) == ["run.csv"]
