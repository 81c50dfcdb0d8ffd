"""``lamarckctl stats``: exit codes, exact messages, and JSON that matches SciPy."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import stats as sps
from typer.testing import CliRunner

from lamarckctl.cli.main import app

runner = CliRunner()


def _run(store_truth, *args):
    return runner.invoke(app, ["--db", str(store_truth.path), "stats", *args])


def _final(store_truth, label):
    return [store_truth.final_mean[r] for r in store_truth.run_ids[label]]


def test_welch_between_two_conditions_matches_scipy(store_truth):
    res = _run(
        store_truth, "welch", "--a", "lamarck,no-novelty", "--b", "darwin,no-novelty", "--json"
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    (test,) = doc["tests"]
    a, b = _final(store_truth, "lamarck,no-novelty"), _final(store_truth, "darwin,no-novelty")
    ref = sps.ttest_ind(a, b, equal_var=False)
    assert test["a"] == "lamarck,no-novelty" and test["b"] == "darwin,no-novelty"
    assert test["n_a"] == 2 and test["n_b"] == 2
    assert test["center_a"] == pytest.approx(np.mean(a))
    assert test["statistic"] == pytest.approx(ref.statistic)
    assert test["df"] == pytest.approx(ref.df)
    assert test["p"] == pytest.approx(ref.pvalue)
    assert doc["metric"] == "final-mean-fitness" and doc["runs_analysed"] == 8


def test_welch_on_the_final_max(store_truth):
    res = _run(store_truth, "welch", "-m", "final-max-fitness", "--a", "darwin,novelty", "--b",
               "lamarck,novelty", "--json")  # fmt: skip
    test = json.loads(res.stdout)["tests"][0]
    maxes = [store_truth.final_max[r] for r in store_truth.run_ids["darwin,novelty"]]
    assert test["center_a"] == pytest.approx(np.mean(maxes))


def test_welch_without_arguments_runs_the_papers_four_comparisons(store_truth):
    res = _run(store_truth, "welch")
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert "Welch's t-test" in lines[0]
    rows = [ln for ln in lines if ln.startswith("│")]
    assert len(rows) == 4
    assert "lamarck,no-novelty" in rows[0] and "darwin,no-novelty" in rows[0]
    assert "lamarck,novelty" in rows[1] and "darwin,novelty" in rows[1]
    # the interrupted run is left out, and stderr says so
    assert "1 run(s) not done are left out" in res.stderr


def test_unknown_condition_is_exit_2_with_the_valid_ones_listed(store_truth):
    res = _run(store_truth, "welch", "--a", "lamarck,novel", "--b", "darwin,novelty")
    assert res.exit_code == 2
    assert res.stderr.strip() == (
        "error: --a 'lamarck,novel' is not a condition; use one of: darwin,no-novelty, "
        "darwin,novelty, lamarck,no-novelty, lamarck,novelty"
    )


def test_only_one_of_a_and_b_is_a_usage_error(store_truth):
    res = _run(store_truth, "welch", "--a", "lamarck,novelty")
    assert res.exit_code == 2
    assert "give both --a and --b" in res.stderr


def test_unknown_metric_is_exit_2(store_truth):
    res = _run(store_truth, "welch", "--metric", "best")
    assert res.exit_code == 2
    assert "final-mean-fitness, final-max-fitness" in res.stderr


def test_too_few_runs_is_a_note_not_a_crash(make_store):
    path = make_store(runs=1).path
    res = runner.invoke(app, ["--db", str(path), "stats", "welch"])
    assert res.exit_code == 0, res.output
    assert "n/a" in res.stdout
    assert "note: lamarck,no-novelty vs darwin,no-novelty: needs at least 2 values per group" in (
        res.stderr
    )
    doc = json.loads(runner.invoke(app, ["--db", str(path), "stats", "welch", "--json"]).stdout)
    assert doc["tests"][0]["p"] is None and doc["tests"][0]["n_a"] == 1


def test_missing_store_is_one_line_and_exit_1(tmp_path):
    res = runner.invoke(app, ["--db", str(tmp_path / "none.db"), "stats", "summary"])
    assert res.exit_code == 1
    assert res.stderr.count("\n") == 1 and res.stderr.startswith("error: no store at")


def test_mannwhitney_groups_with_similarity(store_truth):
    res = _run(store_truth, "mannwhitney", "--a", "lamarck,no-novelty:more", "--b",
               "lamarck,no-novelty:less", "--json")  # fmt: skip
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    done = {r for runs in store_truth.run_ids.values() for r in runs}
    offs = [o for o in store_truth.offspring if o[1] in done]
    median = float(np.median([o[5] for o in offs]))
    assert doc["median_distance"] == pytest.approx(median)
    mine = [o for o in offs if o[1] in store_truth.run_ids["lamarck,no-novelty"]]
    more = [o[3] for o in mine if o[5] <= median]
    less = [o[3] for o in mine if o[5] > median]
    ref = sps.mannwhitneyu(more, less, alternative="two-sided")
    (test,) = doc["tests"]
    assert test["n_a"] == len(more) and test["n_b"] == len(less)
    assert test["statistic"] == ref.statistic and test["p"] == pytest.approx(ref.pvalue)
    assert test["effect"] == pytest.approx(2 * ref.statistic / (len(more) * len(less)) - 1)


def test_mannwhitney_without_arguments_runs_the_similarity_tests(store_truth):
    doc = json.loads(_run(store_truth, "mannwhitney", "--json").stdout)
    assert len(doc["tests"]) == 8


def test_bad_similarity_suffix_is_exit_2(store_truth):
    res = _run(store_truth, "mannwhitney", "--a", "darwin,novelty:most", "--b", "darwin,novelty")
    assert res.exit_code == 2 and ":more, :less" in res.stderr


def test_capped_reports_the_cap_and_the_dropped(store_truth):
    res = _run(store_truth, "capped", "--inheritance", "darwin", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    runs_nov = set(store_truth.run_ids["darwin,novelty"])
    runs_pure = set(store_truth.run_ids["darwin,no-novelty"])
    cap = max(o[4] for o in store_truth.offspring if o[1] in runs_nov)
    pure = [o for o in store_truth.offspring if o[1] in runs_pure]
    assert doc["caps"]["darwin"]["cap"] == pytest.approx(cap)
    assert doc["caps"]["darwin"]["dropped"] == sum(o[4] > cap for o in pure)
    assert doc["tests"][0]["n_a"] == sum(o[4] <= cap for o in pure)
    bad = _run(store_truth, "capped", "--inheritance", "baldwin")
    assert bad.exit_code == 2 and "darwin, lamarck" in bad.stderr


def test_summary_lists_every_test(store_truth):
    res = _run(store_truth, "summary", "--json")
    doc = json.loads(res.stdout)
    assert [t["section"] for t in doc["tests"]] == ["fitness"] * 4 + ["similarity"] * 8 + [
        "capped"
    ] * 2
    table = _run(store_truth, "summary")
    assert table.exit_code == 0
    assert "lamarck,no-novelty (capped)" in table.stdout  # not cut to 80 columns
