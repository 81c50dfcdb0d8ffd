"""``lamarckctl db import``: exports read back into a store, as one experiment.

The use it is for: a campaign split by seed, each seed in a store of its own (on another
machine, in another session). Its exports imported into one store must be what one store
running every seed would hold: the same rows, the same statistics, the same arithmetic on
record. And an import that cannot be right (a run twice, another config, an unfinished run, a
broken file) changes nothing.
"""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from lamarckctl.cli.main import app
from lamarckctl.store.api import Store

runner = CliRunner()

#: Every individual with what identifies it in its run and what it computed, and the
#: fingerprint of the worker that learned it: equal in two stores that hold the same runs (the
#: wall times differ; the round trip below checks they are kept).
ROWS = (
    "SELECT r.inheritance, r.novelty, r.seed, r.status, r.fingerprint AS run_key, "
    "i.birth_generation, i.slot, i.origin, i.genotype_hash, i.viable, i.status AS s, "
    "i.initial_fitness, i.fitness, w.fingerprint AS worker_key, w.kind "
    "FROM individual AS i JOIN run AS r ON r.id = i.run_id "
    "LEFT JOIN worker AS w ON w.id = i.worker_id ORDER BY 1, 2, 3, 6, 7"
)
#: Parent links and populations by the keys of the individuals they join.
LINKS = (
    "SELECT r.seed, c.birth_generation, c.slot, l.role, p.birth_generation, p.slot, l.donor, "
    "l.tree_edit_distance, l.descriptor_distance FROM parent_link AS l "
    "JOIN individual AS c ON c.id = l.child_id JOIN individual AS p ON p.id = l.parent_id "
    "JOIN run AS r ON r.id = c.run_id ORDER BY 1, 2, 3, 4"
)
MEMBERS = (
    "SELECT r.seed, m.generation, m.rank, i.birth_generation, i.slot, m.novelty, "
    "m.combined_fitness FROM population AS m JOIN individual AS i ON i.id = m.individual_id "
    "JOIN run AS r ON r.id = m.run_id ORDER BY 1, 2, 3"
)


def _cli(db: Path, *args: str):
    return runner.invoke(app, ["--db", str(db), *args])


def _ok(db: Path, *args: str) -> str:
    res = _cli(db, *args)
    assert res.exit_code == 0, res.output
    return res.stdout


def _query(db: Path, sql: str) -> list[dict[str, str]]:
    return list(csv.DictReader(_ok(db, "query", "--csv", sql).splitlines()))


def _counts(db: Path) -> dict[str, int]:
    with Store.open(db, readonly=True) as st:
        return st.count_rows()


@pytest.fixture(scope="module")
def campaign(tmp_path_factory, tiny_toml):
    """Seeds 1 and 2 of lamarck,novelty in a store each, and both in one store."""
    root = tmp_path_factory.mktemp("campaign")

    def run(name: str, seeds: str) -> Path:
        db = root / f"{name}.db"
        _ok(db, "init", "--config", str(tiny_toml), "--name", "split")
        _ok(db, "run", "--inheritance", "lamarck", "--novelty", "--seeds", seeds, "--backend",
            "inline")  # fmt: skip
        return db

    parts = [run("seed1", "1"), run("seed2", "2")]
    whole = run("whole", "1-2")
    exports = []
    for db in parts:
        out = root / f"export-{db.stem}"
        _ok(db, "export", "-o", str(out))
        exports.append(out / "split")
    return {"root": root, "parts": parts, "whole": whole, "exports": exports}


def test_seeds_imported_from_their_exports_equal_one_store_that_ran_them_all(campaign, tmp_path):
    merged = tmp_path / "merged.db"
    _ok(merged, "db", "import", *map(str, campaign["exports"]))
    whole = campaign["whole"]
    for sql in (ROWS, LINKS, MEMBERS):
        assert _query(merged, sql) == _query(whole, sql)
    assert _query(merged, ROWS)[0]["worker_key"]  # the arithmetic came along
    # The statistics see one experiment of both seeds.
    summary = _ok(merged, "stats", "summary", "--conditions", "lamarck,novelty", "--json")
    assert json.loads(summary) == json.loads(
        _ok(whole, "stats", "summary", "--conditions", "lamarck,novelty", "--json")
    )
    gens = "SELECT seed, generation, mean_fitness, max_fitness FROM generation_stats AS g " \
        "JOIN run AS r ON r.id = g.run_id ORDER BY 1, 2"  # fmt: skip
    assert _query(merged, gens) == _query(whole, gens)


def test_an_export_of_the_import_is_the_export_it_came_from(campaign, tmp_path):
    merged = tmp_path / "one.db"
    _ok(merged, "db", "import", str(campaign["exports"][0]))
    _ok(merged, "export", "-o", str(tmp_path / "again"))
    original, again = campaign["exports"][0], tmp_path / "again" / "split"
    # Ids start at 1 in a new store, as they did in the store it came from: byte for byte,
    # but for the run's message, which says it was imported.
    for f in sorted(original.glob("*.csv")):
        if f.name != "run.csv":
            assert (again / f.name).read_bytes() == f.read_bytes(), f.name
    runs_before = list(csv.DictReader((original / "run.csv").open()))
    runs_after = list(csv.DictReader((again / "run.csv").open()))
    assert [{**r, "message": ""} for r in runs_after] == [{**r, "message": ""} for r in runs_before]
    assert all(r["message"].startswith("imported from an export") for r in runs_after)


def test_tags_go_with_their_experiment_and_runs(campaign, tmp_path):
    """A researcher's tags survive a split campaign: each part's run tags stay on its runs, and
    the experiment holds every part's tags once."""
    parts = []
    for n, db in enumerate(campaign["parts"], start=1):
        copy = tmp_path / db.name
        shutil.copy(db, copy)
        with Store.open(copy) as st:
            exp = st.find_experiment("split")
            st.tag_experiment(exp.id, add=["campaign", f"part-{n}"])
            (run,) = st.list_runs(exp.id)
            st.tag_run(run.id, add=[f"seed-{run.seed}"])
        _ok(copy, "export", "-o", str(tmp_path / f"out-{n}"))
        parts.append(tmp_path / f"out-{n}" / "split")
    merged = tmp_path / "merged.db"
    _ok(merged, "db", "import", *map(str, parts))
    with Store.open(merged, readonly=True) as st:
        exp = st.find_experiment("split")
        assert exp.tags == ("campaign", "part-1", "part-2")
        assert {r.seed: r.tags for r in st.list_runs(exp.id)} == {1: ("seed-1",), 2: ("seed-2",)}
    # A tag row that names another experiment than its export's is a damaged export.
    tags = parts[0] / "experiment_tag.csv"
    rows = list(csv.DictReader(tags.open()))
    _write(tags, [{**rows[0], "experiment_id": "99"}])
    (parts[0] / "manifest.json").unlink()  # the row check, not the manifest's
    res = _cli(tmp_path / "other.db", "db", "import", str(parts[0]))
    assert res.exit_code != 0
    assert "experiment_tag.csv: a row refers to experiment 99" in res.output
    assert not (tmp_path / "other.db").exists()
    # A run tag listed twice, or one `run tag` would refuse: one line, nothing written.
    run_tags = parts[1] / "run_tag.csv"
    (row,) = list(csv.DictReader(run_tags.open()))
    (parts[1] / "manifest.json").unlink()
    for rows, said in (
        ([row, row], "run_tag.csv: tag 'seed-2' is listed twice for run_id"),
        ([{**row, "tag": "two words"}], "run_tag.csv: tag 'two words': has a space"),
    ):
        _write(run_tags, rows)
        res = _cli(tmp_path / "other.db", "db", "import", str(parts[1]))
        assert res.exit_code != 0 and said in res.output, res.output
        assert len(res.output.strip().splitlines()) == 1
        assert not (tmp_path / "other.db").exists()
    # An export from before tags were exported (no tag files) imports as before.
    for name in ("run_tag.csv", "experiment_tag.csv"):
        (parts[1] / name).unlink()
    _ok(tmp_path / "old.db", "db", "import", str(parts[1]))
    with Store.open(tmp_path / "old.db", readonly=True) as st:
        exp = st.find_experiment("split")
        assert exp.tags == () and [r.tags for r in st.list_runs(exp.id)] == [()]


def test_a_run_imported_twice_is_refused_and_changes_nothing(campaign, tmp_path):
    merged = tmp_path / "twice.db"
    _ok(merged, "db", "import", str(campaign["exports"][0]))
    before = _counts(merged)
    res = _cli(merged, "db", "import", str(campaign["exports"][1]), str(campaign["exports"][0]))
    assert res.exit_code == 2
    assert "already has a run of lamarck,novelty seed 1" in res.output
    assert "count twice" in res.output
    assert _counts(merged) == before  # the first folder's runs were not kept either


def test_an_experiment_of_the_same_name_with_another_config_is_refused(campaign, tmp_path):
    other = tmp_path / "other.db"
    _ok(other, "init", "--preset", "test", "--name", "split")
    before = _counts(other)
    res = _cli(other, "db", "import", str(campaign["exports"][0]))
    assert res.exit_code == 2
    assert "has another config" in res.output
    assert "here," in res.output and "in the export" in res.output  # the first key that differs
    assert _counts(other) == before


def test_an_unfinished_run_is_refused_unless_left_out(store_truth, tmp_path):
    # The synthetic store has one interrupted run among its done ones.
    _ok(store_truth.path, "export", "-o", str(tmp_path / "x"))
    folder = tmp_path / "x" / "synthetic"
    db = tmp_path / "in.db"
    res = _cli(db, "db", "import", str(folder))
    assert res.exit_code == 2
    assert "is interrupted" in res.output and "--finished-only" in res.output
    assert not db.exists()  # the refused import made no store
    res = _cli(db, "db", "import", str(folder), "--finished-only")
    assert res.exit_code == 0, res.output
    assert "left out 1 unfinished run" in res.output
    with Store.open(store_truth.path, readonly=True) as st:
        done = [r for r in st.list_runs() if r.status.value == "done"]
    assert _counts(db)["run"] == len(done)


def test_an_imported_run_analyses_but_does_not_extend(campaign, tmp_path):
    merged = tmp_path / "m.db"
    _ok(merged, "db", "import", str(campaign["exports"][0]))
    res = _cli(merged, "run", "extend", "1", "--generations", "5")
    assert res.exit_code != 0
    assert "imported from an export" in res.output and "store it was computed in" in res.output
    with Store.open(merged, readonly=True) as st:
        assert st.get_run(1).status.value == "done"  # unchanged
    res = _cli(merged, "inspect", "run", "1")
    assert res.exit_code == 0 and "imported from an export" in res.output


def test_extending_an_imported_run_with_a_computed_one_changes_neither(campaign, tmp_path):
    # Every run is checked before any is changed: the computed run is not left extended.
    mixed = tmp_path / "mixed.db"
    shutil.copy(campaign["parts"][0], mixed)  # seed 1, computed here
    _ok(mixed, "db", "import", str(campaign["exports"][1]))  # seed 2, imported
    res = _cli(mixed, "run", "extend", "1", "2", "--generations", "5")
    assert res.exit_code != 0 and "run 2 was imported" in res.output
    with Store.open(mixed, readonly=True) as st:
        assert [(r.status.value, r.generations) for r in st.list_runs()] == [("done", None)] * 2


def _old(damage):
    """The damage done to an export without a manifest (as exports were before it), so the
    checks of the rows themselves are what refuses it."""

    def old(d: Path) -> None:
        (d / "manifest.json").unlink()
        damage(d)

    return old


def _manifest_entry(d: Path, name: str, key: str, value: object) -> None:
    path = d / "manifest.json"
    doc = json.loads(path.read_text())
    doc["files"][name][key] = value
    path.write_text(json.dumps(doc))


@pytest.mark.parametrize(
    ("damage", "says"),
    [
        (lambda d: (d / "population.csv").unlink(), "has no population.csv"),
        # with the manifest: a file cut at a line end, which the rows alone cannot show
        (lambda d: _drop_last_row(d / "individual.csv"), "individual.csv is not the file the"),
        (lambda d: _cut(d / "population.csv", 30), "population.csv ends in the middle of a row"),
        (lambda d: _manifest_entry(d, "run.csv", "sha256", "0" * 64), "run.csv is not the file"),
        (lambda d: (d / "manifest.json").write_text("{}"), "manifest.json is damaged"),
        (lambda d: _manifest_drop(d, "archive.csv"), "archive.csv is not in"),
        # without one (an older export): the rows' own checks
        (_old(lambda d: _edit(d / "individual.csv", "fitness", "fast")), "individual.csv, line 2"),
        (_old(lambda d: _drop_column(d / "run.csv", "seed")), "has no column 'seed'"),
        (_old(lambda d: _drop_last_row(d / "individual.csv")), "which individual.csv does not"),
    ],
)
def test_a_broken_export_is_refused_in_one_line_and_writes_nothing(
    campaign, tmp_path, damage, says
):
    folder = tmp_path / "broken"
    shutil.copytree(campaign["exports"][0], folder)
    damage(folder)
    db = tmp_path / "b.db"
    good = campaign["exports"][1]
    res = _cli(db, "db", "import", str(good), str(folder))  # the good one first
    assert res.exit_code == 2
    assert says in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert not db.exists()  # a refused import into a new store leaves no store behind
    # Into a store that has runs: none is added, none is lost.
    kept = tmp_path / "kept.db"
    _ok(kept, "db", "import", str(good))
    before = _counts(kept)
    assert _cli(kept, "db", "import", str(folder)).exit_code == 2
    assert _counts(kept) == before


def test_line_ends_changed_by_a_repository_do_not_count(campaign, tmp_path):
    folder = tmp_path / "lf"
    shutil.copytree(campaign["exports"][0], folder)
    for path in folder.glob("*.csv"):  # as git with core.autocrlf = input stores them
        path.write_bytes(path.read_bytes().replace(b"\r\n", b"\n"))
    _ok(tmp_path / "lf.db", "db", "import", str(folder))
    _ok(tmp_path / "crlf.db", "db", "import", str(campaign["exports"][0]))
    assert _counts(tmp_path / "lf.db") == _counts(tmp_path / "crlf.db")


def test_a_folder_that_is_not_an_export_makes_no_store(tmp_path):
    db = tmp_path / "none.db"
    res = _cli(db, "db", "import", str(tmp_path / "missing"))
    assert res.exit_code == 2
    assert "is not a folder" in res.output and "experiment.csv" in res.output
    assert not db.exists()


def _edit(path: Path, column: str, value: str) -> None:
    rows = list(csv.DictReader(path.open()))
    rows[0][column] = value
    _write(path, rows)


def _drop_column(path: Path, column: str) -> None:
    rows = [{k: v for k, v in r.items() if k != column} for r in csv.DictReader(path.open())]
    _write(path, rows)


def _write(path: Path, rows: list[dict[str, str]]) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def _cut(path: Path, n: int) -> None:
    path.write_bytes(path.read_bytes()[:-n])


def _manifest_drop(d: Path, name: str) -> None:
    path = d / "manifest.json"
    doc = json.loads(path.read_text())
    del doc["files"][name]
    path.write_text(json.dumps(doc))


def _drop_last_row(path: Path) -> None:
    _write(path, list(csv.DictReader(path.open()))[:-1])
