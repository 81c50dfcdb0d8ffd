"""``lamarckctl export``: every row of the experiment's tables, exact values, both formats."""

from __future__ import annotations

import csv

import pytest
from typer.testing import CliRunner

from lamarckctl.analysis.data import DEFAULT_TABLES
from lamarckctl.cli.main import app
from lamarckctl.store.api import Store

runner = CliRunner()


def _export(store_truth, *args):
    return runner.invoke(app, ["--db", str(store_truth.path), "export", *args])


def _csv(path):
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_csv_export_writes_every_row_of_the_main_tables(store_truth, tmp_path):
    res = _export(store_truth, "-o", str(tmp_path))
    assert res.exit_code == 0, res.output
    assert [p.rsplit("/", 1)[-1] for p in res.stdout.split()] == [
        f"{t}.csv" for t in DEFAULT_TABLES
    ]
    with Store.open(store_truth.path, readonly=True) as store:
        counts = store.count_rows()
    for table in ("experiment", "run", "individual", "parent_link", "population"):
        assert len(_csv(tmp_path / f"{table}.csv")) == counts[table]  # the store has one experiment
    runs = _csv(tmp_path / "run.csv")
    assert {r["novelty"] for r in runs} == {"True", "False"}
    assert {r["status"] for r in runs} == {"done", "interrupted"}


def test_csv_floats_are_exact(store_truth, tmp_path):
    _export(store_truth, "-o", str(tmp_path), "--tables", "individual")
    rows = {int(r["id"]): r for r in _csv(tmp_path / "individual.csv")}
    for iid, _run, _gen, initial, fitness, _dist in store_truth.offspring:
        assert float(rows[iid]["initial_fitness"]) == initial
        assert float(rows[iid]["fitness"]) == fitness
    nonviable = [r for r in rows.values() if r["viable"] == "False"]
    assert nonviable and all(r["initial_fitness"] == "" for r in nonviable)  # NULL is empty


def test_parent_links_carry_the_donor_distance(store_truth, tmp_path):
    _export(store_truth, "-o", str(tmp_path), "--tables", "parent_link")
    links = {int(r["child_id"]): r for r in _csv(tmp_path / "parent_link.csv")}
    for iid, *_, dist in store_truth.offspring:
        assert links[iid]["donor"] == "True"
        assert float(links[iid]["descriptor_distance"]) == dist


def test_parquet_export_round_trips(store_truth, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    res = _export(store_truth, "-o", str(tmp_path), "-f", "parquet", "--tables", "run,individual")
    assert res.exit_code == 0, res.output
    runs = pq.read_table(tmp_path / "run.parquet")
    assert runs.num_rows == 9
    assert str(runs.schema.field("novelty").type) == "bool"
    ind = pq.read_table(tmp_path / "individual.parquet").to_pydict()
    by_id = dict(zip(ind["id"], ind["fitness"], strict=True))
    iid, *_, fitness, _ = store_truth.offspring[0]
    assert by_id[iid] == fitness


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
