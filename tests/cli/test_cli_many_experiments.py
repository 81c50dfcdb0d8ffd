"""A store with many experiments: the default marked, one -e, runs of all, comparisons across
experiments, config diffs, tags and notes, removal, backup, extension, empty selections, and
stored configs that today's rules refuse."""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps
from synthetic_store import build_store

from lamarckctl.cli.main import app
from lamarckctl.store.api import Store

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"


@pytest.fixture
def two(runner, finished_store, tmp_path):
    """Experiment 'tiny' (one done run) and a newer, empty one, 'quick' (the demo preset)."""
    path = tmp_path / "two.db"
    shutil.copy2(finished_store, path)
    res = runner.invoke(app, ["--db", str(path), "init", "--preset", "demo", "--name", "quick"])
    assert res.exit_code == 0, res.output
    return path


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """Two synthetic experiments, 'test' and 'budget16', with every condition."""
    path = tmp_path_factory.mktemp("pair") / "pair.db"
    a = build_store(path, name="test", seed=1)
    b = build_store(path, name="budget16", seed=2, budget=16)
    return path, a, b


def _run(runner, path, *args, code=0):
    res = runner.invoke(app, ["--db", str(path), *args])
    assert res.exit_code == code, res.output
    return res


# -- the default and one -e ----------------------------------------------------------------------
def test_inspect_experiments_marks_the_default(runner, two):
    res = _run(runner, two, "inspect", "experiments")
    lines = res.stdout.splitlines()
    assert any(line.split()[:3] == ["2", "*", "quick"] for line in lines)
    assert not any(line.split()[:2] == ["1", "*"] for line in lines)
    assert "* the default of --experiment (the newest)" in res.stderr


@pytest.mark.parametrize(
    "command",
    [["stats", "welch"], ["inspect", "runs"], ["report", "-o", "r"], ["export", "-o", "x"]],
    ids=" ".join,
)
def test_a_repeated_experiment_option_is_an_error(runner, two, command, tmp_path):
    res = _run(runner, two, *command, "-e", "tiny", "--experiment", "quick", code=2)
    assert res.stderr.startswith("error: -e/--experiment given 2 times; a command uses one ")
    assert "EXP:CONDITION" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "r").exists() and not (tmp_path / "x").exists()


def test_a_repeated_value_option_is_an_error_everywhere(runner, two):
    res = _run(runner, two, "run", "--seed", "1", "--seed", "2", "--inheritance", "darwin",
               "--dry-run", code=2)  # fmt: skip
    assert res.stderr.startswith("error: --seed given 2 times; it takes one value; give it once")
    res = _run(runner, two, "run", "--novelty", "--no-novelty", "--inheritance", "darwin",
               "--dry-run", code=2)  # fmt: skip
    assert res.stderr.startswith("error: --novelty/--no-novelty given 2 times")


# -- empty selections ----------------------------------------------------------------------------
NO_RUNS = (
    "error: experiment 'quick' (id 2, the newest) has no runs; start one with "
    "`lamarckctl run -e quick --inheritance darwin` (or --conditions all), or choose 'tiny' "
    "(id 1), which has 1, with --experiment tiny"
)


@pytest.mark.parametrize(
    "command",
    [["inspect", "runs"], ["inspect", "best"], ["stats", "welch"], ["stats", "summary"],
     ["report", "-o", "rep"], ["plot", "fitness", "-o", "fig"]],
    ids=" ".join,
)  # fmt: skip
def test_an_experiment_without_runs_is_an_error_that_says_how_to_start_one(
    runner, two, command, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    res = _run(runner, two, *command, code=2)
    assert res.stderr.strip() == NO_RUNS
    assert res.stdout == "" and not (tmp_path / "rep").exists() and not (tmp_path / "fig").exists()


def test_inspect_runs_all_lists_every_experiments_runs(runner, two, pair):
    res = _run(runner, two, "inspect", "runs", "--all", "--json")
    assert [(r["experiment"], r["run"]) for r in json.loads(res.stdout)] == [("tiny", 1)]
    path, a, b = pair
    rows = json.loads(_run(runner, path, "inspect", "runs", "--all", "--json").stdout)
    assert {r["experiment"] for r in rows} == {"test", "budget16"} and len(rows) == 18
    res = _run(runner, two, "inspect", "runs", "--all", "-e", "tiny", code=2)
    assert res.stderr.startswith("error: use either --experiment or --all, not both")


# -- comparisons across experiments --------------------------------------------------------------
def test_welch_compares_a_condition_of_two_experiments(runner, pair):
    path, a, b = pair
    res = _run(runner, path, "stats", "welch", "--a", "test:lamarck,no-novelty",
               "--b", "budget16:lamarck,no-novelty", "--json")  # fmt: skip
    doc = json.loads(res.stdout)
    assert doc["experiments"] == ["test", "budget16"] and doc["experiment"] is None
    (row,) = doc["tests"]
    xa = [a.final_mean[r] for r in a.run_ids["lamarck,no-novelty"]]
    xb = [b.final_mean[r] for r in b.run_ids["lamarck,no-novelty"]]
    want = sps.ttest_ind(xa, xb, equal_var=False)
    assert (row["a"], row["b"]) == ("test:lamarck,no-novelty", "budget16:lamarck,no-novelty")
    assert (row["n_a"], row["n_b"]) == (2, 2)
    assert row["center_a"] == pytest.approx(np.mean(xa)) and row["p"] == pytest.approx(want.pvalue)
    table = _run(runner, path, "stats", "welch", "--a", "test:lamarck,no-novelty",
                 "--b", "budget16:lamarck,no-novelty")  # fmt: skip
    assert "experiments 'test' and 'budget16'" in table.stdout


def test_an_operand_without_an_experiment_is_of_the_experiment_option(runner, pair):
    path, a, b = pair
    doc = json.loads(
        _run(
            runner,
            path,
            "stats",
            "welch",
            "-e",
            "test",
            "--a",
            "darwin,novelty",
            "--b",
            "budget16:darwin,novelty",
            "--json",
        ).stdout  # fmt: skip
    )
    (row,) = doc["tests"]
    xb = [b.final_mean[r] for r in b.run_ids["darwin,novelty"]]
    assert row["a"] == "test:darwin,novelty" and row["center_b"] == pytest.approx(np.mean(xb))


def test_mannwhitney_and_paired_across_experiments(runner, pair):
    path, a, b = pair
    doc = json.loads(
        _run(
            runner,
            path,
            "stats",
            "mannwhitney",
            "--a",
            "test:lamarck,novelty",
            "--b",
            "budget16:lamarck,novelty",
            "--json",
        ).stdout  # fmt: skip
    )
    (row,) = doc["tests"]
    runs_a, runs_b = set(a.run_ids["lamarck,novelty"]), set(b.run_ids["lamarck,novelty"])
    xa = [o[3] for o in a.offspring if o[1] in runs_a]
    xb = [o[3] for o in b.offspring if o[1] in runs_b]
    want = sps.mannwhitneyu(xa, xb, alternative="two-sided")
    assert (row["n_a"], row["n_b"]) == (len(xa), len(xb))
    assert row["statistic"] == pytest.approx(want.statistic)
    doc = json.loads(
        _run(
            runner,
            path,
            "stats",
            "paired",
            "--a",
            "test:darwin,no-novelty",
            "--b",
            "budget16:darwin,no-novelty",
            "--json",
        ).stdout  # fmt: skip
    )
    assert doc["pairs"][0]["seeds"] == [100, 101] and doc["tests"][0]["n_a"] == 2


@pytest.mark.parametrize(
    ("a", "b", "message"),
    [
        ("nope:lamarck,novelty", "lamarck,novelty", "error: no experiment 'nope' in"),
        ("test:lamark,novelty", "lamarck,novelty",
         "error: --a 'test:lamark,novelty' is not a condition; use one of"),
        ("test:lamarck,novelty", "test:lamarck,novelty",
         "error: --a and --b are the same condition"),
    ],
)  # fmt: skip
def test_bad_operands_are_one_line_errors(runner, pair, a, b, message):
    path, *_ = pair
    res = _run(runner, path, "stats", "welch", "--a", a, "--b", b, code=2)
    assert res.stderr.startswith(message) and len(res.stderr.strip().splitlines()) == 1


def test_report_compares_experiments(runner, pair, tmp_path):
    path, a, b = pair
    out = tmp_path / "rep"
    _run(runner, path, "report", "-e", "test", "--compare", "budget16", "-o", str(out))
    page = (out / "index.html").read_text()
    assert (out / "experiments.png").stat().st_size > 0
    assert "Compared with other experiments" in page and "test vs budget16" in page
    assert "<td>learning.budget</td><td>8</td><td>16</td>" in page
    for cond in ("darwin,no-novelty", "darwin,novelty", "lamarck,no-novelty", "lamarck,novelty"):
        assert f"<td>test:{cond}</td><td>budget16:{cond}</td>" in page
    res = _run(runner, path, "report", "-e", "test", "--compare", "1", "-o", str(out),
               "--force", code=2)  # fmt: skip
    assert "is the experiment the report is of" in res.stderr


def test_the_compared_report_fits_a_1200_px_page_in_chromium(runner, pair, tmp_path):
    from htmlpage import chromium, laid_out_widths

    if chromium() is None:
        pytest.skip("no Chromium on PATH (apt-get install chromium)")
    path, *_ = pair
    out = tmp_path / "rep"
    _run(runner, path, "report", "-e", "test", "--compare", "budget16", "-o", str(out),
         "--dpi", "40")  # fmt: skip
    widths = laid_out_widths((out / "index.html").read_text(encoding="utf-8"), out, 1200)
    assert widths["scroll"] <= widths["client"] == 1200, widths


# -- experiment diff, tags and notes -------------------------------------------------------------
def test_experiment_diff_lists_the_keys_that_differ_with_both_values(runner, two):
    doc = json.loads(_run(runner, two, "experiment", "diff", "tiny", "quick", "--json").stdout)
    diffs = {d["key"]: (d["a"], d["b"]) for d in doc["differences"]}
    assert diffs["evolution.mu"] == (4, 6) and diffs["body.init_depths"] == ([3, 4], [2, 3, 4])
    assert "learning.engine" not in diffs  # the same in both
    table = _run(runner, two, "experiment", "diff", "tiny", "quick").stdout
    assert table.split("\n")[0].split() == ["key", "tiny", "quick"]
    same = _run(runner, two, "experiment", "diff", "tiny", "1").stdout
    assert same.strip() == "experiments 'tiny' and 'tiny' have the same config"
    res = _run(runner, two, "experiment", "diff", "tiny", "nope", code=2)
    assert res.stderr.startswith("error: no experiment 'nope'")


def test_tags_and_notes_are_set_by_a_command_and_shown_by_inspect(runner, two):
    assert _run(runner, two, "run", "tag", "1", "baseline", "pilot").stdout.strip() == (
        "run 1: tags baseline, pilot"
    )
    _run(runner, two, "run", "note", "1", "first try, 4 episodes")
    _run(runner, two, "experiment", "tag", "tiny", "small")
    _run(runner, two, "experiment", "note", "quick", "waiting for a machine")
    runs = json.loads(_run(runner, two, "inspect", "runs", "-e", "tiny", "--json").stdout)
    assert (runs[0]["tags"], runs[0]["note"]) == (["baseline", "pilot"], "first try, 4 episodes")
    table = _run(runner, two, "inspect", "runs", "-e", "tiny").stdout
    assert "baseline, pilot" in table and table.splitlines()[0].split()[-1] == "tags"
    res = _run(runner, two, "inspect", "run", "1")
    assert "tags baseline, pilot" in res.stderr and "note: first try, 4 episodes" in res.stderr
    exps = json.loads(_run(runner, two, "inspect", "experiments", "--json").stdout)
    assert [(e["tags"], e["note"]) for e in exps] == [
        (["small"], None),
        ([], "waiting for a machine"),
    ]
    _run(runner, two, "run", "tag", "1", "pilot", "--remove")
    _run(runner, two, "run", "note", "1", "--clear")
    with Store.open(two, readonly=True) as st:
        run = st.get_run(1)
        assert (run.tags, run.note) == (("baseline",), None)
    res = _run(runner, two, "run", "tag", "1", "two words", code=2)
    assert res.stderr.startswith("error: tag 'two words': has a space")
    res = _run(runner, two, "run", "note", "1", code=2)
    assert res.stderr.startswith("error: give the note's TEXT (or --clear")


# -- removal and backup --------------------------------------------------------------------------
def _counts(path: Path) -> dict[str, int]:
    with Store.open(path, readonly=True) as st:
        return st.count_rows()


def test_run_rm_previews_asks_and_removes_everything_the_run_owns(runner, two):
    before = _counts(two)
    preview = _run(runner, two, "run", "rm", "1", "--dry-run", "--json")
    would = json.loads(preview.stdout)["would_remove"]
    assert would["run"] == 1 and would["individual"] == before["individual"]
    assert _counts(two) == before
    res = _run(runner, two, "run", "rm", "1", code=2)  # no terminal to ask, no --yes
    assert res.stderr.startswith("error: removing run 1 (run 1, individual ")
    assert "give --yes to remove it" in res.stderr and _counts(two) == before
    res = _run(runner, two, "run", "rm", "1", "--yes")
    assert res.stdout.startswith("removed run 1: run 1, individual ")
    after = _counts(two)
    assert after["run"] == 0 and after["individual"] == 0 and after["cma_state"] == 0
    assert after["experiment"] == 2  # the experiment stays
    res = _run(runner, two, "run", "rm", "1", "--yes", code=2)
    assert res.stderr.startswith("error: no run with id 1")


def test_rm_refuses_a_run_held_by_a_live_driver(runner, two):
    with Store.open(two) as st:
        st.set_run_status(1, "interrupted")
        st.claim_run(1, "another-host", 4242)
    before = _counts(two)
    for command in (["run", "rm", "1"], ["experiment", "rm", "tiny"]):
        res = _run(runner, two, *command, "--yes", code=1)
        assert res.stderr.startswith(
            "error: run 1 is held by a live driver (another-host pid 4242, heartbeat "
        )
        assert "stop that driver (Ctrl-C or SIGTERM) before removing it" in res.stderr
    assert _counts(two) == before


def test_experiment_rm_removes_it_with_its_runs(runner, two):
    res = _run(runner, two, "experiment", "rm", "tiny", "--yes", "--json")
    removed = json.loads(res.stdout)["removed"]
    assert removed["experiment"] == 1 and removed["run"] == 1
    exps = json.loads(_run(runner, two, "inspect", "experiments", "--json").stdout)
    assert [e["name"] for e in exps] == ["quick"] and _counts(two)["individual"] == 0


def test_db_backup_writes_a_copy_that_opens(runner, two, tmp_path):
    dest = tmp_path / "backups" / "copy.db"
    res = _run(runner, two, "db", "backup", str(dest))
    assert res.stdout.startswith(f"{two}: backed up to {dest} (")
    assert _counts(dest) == _counts(two)
    res = _run(runner, two, "db", "backup", str(dest), code=2)
    assert res.stderr.startswith(f"error: DEST {dest}: exists; give --force")
    _run(runner, two, "db", "backup", str(dest), "--force")
    res = _run(runner, tmp_path / "missing.db", "db", "backup", str(tmp_path / "b.db"), code=2)
    assert res.stderr.startswith("error: no store at") and not (tmp_path / "b.db").exists()


# -- extension -----------------------------------------------------------------------------------
def test_run_extend_runs_a_finished_run_on(runner, two):
    res = _run(runner, two, "run", "extend", "1", "--generations", "2", "--backend", "inline",
               code=2)  # fmt: skip
    assert res.stderr.startswith(
        "error: --generations: run 1 is planned for 2 generations; give more than 2"
    )
    res = _run(runner, two, "run", "extend", "1", "-g", "3", "--backend", "inline", "--json")
    (row,) = json.loads(res.stdout)
    assert (row["status"], row["generation"], row["generations"]) == ("done", 3, 3)
    runs = json.loads(_run(runner, two, "inspect", "runs", "-e", "tiny", "--json").stdout)
    assert (runs[0]["generations"], runs[0]["extended"]) == (3, True)


# -- a stored config that today's rules refuse ---------------------------------------------------
@pytest.fixture
def old_store(runner, tmp_path):
    """The committed store of revision 0001 (its config: tournament_size 3 > mu 2), upgraded."""
    path = tmp_path / "old.db"
    shutil.copy(FIXTURES / "store-0001.db", path)
    _run(runner, path, "db", "upgrade", str(path))
    return path


PROBLEM = "evolution.tournament_size: must be <= mu (2), got 3"


@pytest.mark.parametrize(
    "command",
    [["inspect", "runs"], ["inspect", "experiments"], ["stats", "welch"],
     ["stats", "welch", "--include-unfinished"], ["inspect", "runs", "--all"]],
    ids=" ".join,
)  # fmt: skip
def test_a_stored_config_todays_rules_refuse_still_reads(runner, old_store, command):
    res = _run(runner, old_store, *command)
    notes = [line for line in res.stderr.splitlines() if "today's rules refuse" in line]
    assert notes == [
        f"note: experiment 'fixture' (id 1) has a stored config that today's rules refuse "
        f"({PROBLEM} (and 1 more)); it is read as stored, but `run` and `resume` refuse it"
    ]
    assert res.stdout.strip()


def test_the_old_store_reads_what_it_holds(runner, old_store):
    runs = json.loads(_run(runner, old_store, "inspect", "runs", "--json").stdout)
    assert [(r["run"], r["condition"], r["seed"], r["status"], r["generation"]) for r in runs] == [
        (1, "lamarck,novelty", 3, "interrupted", 1)
    ]
    assert runs[0]["mean_fitness"] == pytest.approx(1.35)
    doc = json.loads(
        _run(runner, old_store, "stats", "welch", "--include-unfinished", "--json").stdout
    )
    assert doc["runs_analysed"] == 1


@pytest.mark.parametrize(
    "command",
    [["run", "--inheritance", "lamarck", "--novelty", "--dry-run"], ["resume"],
     ["resume", "--run", "1"], ["run", "extend", "1", "-g", "9"]],
    ids=" ".join,
)  # fmt: skip
def test_only_running_refuses_a_stored_config_todays_rules_refuse(runner, old_store, command):
    res = _run(runner, old_store, *command, code=2)
    assert res.stderr.strip().splitlines() == [
        f"error: experiment 'fixture' has a stored config this lamarckctl refuses to run "
        f"({PROBLEM} (and 1 more)); its runs can be read but not run or resumed: start a new "
        "experiment with a valid config (`lamarckctl init --config FILE --name NAME`), or run "
        "this one with lamarckctl 0.1.0, which made it"
    ]
    con = sqlite3.connect(old_store)
    assert con.execute("SELECT status, generations FROM run").fetchall() == [("interrupted", None)]
    con.close()
