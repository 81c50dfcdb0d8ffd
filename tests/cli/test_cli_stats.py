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
    rows = [ln for ln in lines[1:] if "novelty" in ln]
    assert len(rows) == 4
    assert "lamarck,no-novelty" in rows[0] and "darwin,no-novelty" in rows[0]
    assert "lamarck,novelty" in rows[1] and "darwin,novelty" in rows[1]
    # the interrupted run is left out, and stderr says so
    assert "1 run not done is left out" in res.stderr


def test_unknown_condition_is_exit_2_with_the_valid_ones_listed(store_truth):
    res = _run(store_truth, "welch", "--a", "lamarck,novel", "--b", "darwin,novelty")
    assert res.exit_code == 2
    assert res.stderr.strip() == (
        "error: --a 'lamarck,novel' is not a condition; use one of: darwin,no-novelty, "
        "darwin,novelty, lamarck,no-novelty, lamarck,novelty, or INHERITANCE,NOVELTY with an "
        "inheritance of lamarck-mean, lamarck-best, lamarck-gated, lamarck-scaled; or "
        "EXPERIMENT:CONDITION for another experiment's"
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


def test_missing_store_is_one_line_and_exit_2(tmp_path):
    res = runner.invoke(app, ["--db", str(tmp_path / "none.db"), "stats", "summary"])
    assert res.exit_code == 2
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
    ] * 2 + ["paired"] * 8 + ["similarity-runs"] * 8
    table = _run(store_truth, "summary")
    assert table.exit_code == 0
    assert "lamarck,no-novelty (capped)" in table.stdout  # not cut to 80 columns


# -- effects, paired tests, power -----------------------------------------------------------------
def test_welch_json_has_the_effects_and_the_table_shows_them(store_truth):
    args = ("welch", "--a", "lamarck,no-novelty", "--b", "darwin,no-novelty")
    (test,) = json.loads(_run(store_truth, *args, "--json").stdout)["tests"]
    a, b = _final(store_truth, "lamarck,no-novelty"), _final(store_truth, "darwin,no-novelty")
    ci = sps.ttest_ind(a, b, equal_var=False).confidence_interval()
    assert test["difference"] == pytest.approx(np.mean(a) - np.mean(b))
    assert (test["difference_low"], test["difference_high"]) == pytest.approx((ci.low, ci.high))
    assert test["effect_name"] == "hedges-g" and test["effect_low"] < test["effect"]
    assert "g [95% CI]" in _run(store_truth, *args).stdout


def test_paired_matches_scipy_over_the_seeds(store_truth):
    res = _run(store_truth, "paired", "--a", "lamarck,novelty", "--b", "darwin,novelty", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    t_test, w_test = doc["tests"]
    # both conditions have the done runs of seeds 100 and 101, in that order
    a, b = _final(store_truth, "lamarck,novelty"), _final(store_truth, "darwin,novelty")
    ref = sps.ttest_rel(a, b)
    assert (t_test["test"], t_test["section"], t_test["n_a"]) == ("paired-t", "paired", 2)
    assert t_test["statistic"] == pytest.approx(ref.statistic)
    assert t_test["p"] == pytest.approx(ref.pvalue) and t_test["df"] == 1.0
    assert t_test["effect_name"] == "cohens-dz"
    assert w_test["test"] == "wilcoxon" and w_test["p"] == pytest.approx(sps.wilcoxon(a, b).pvalue)
    assert doc["pairs"] == [
        {"a": "lamarck,novelty", "b": "darwin,novelty", "seeds": [100, 101], "only_a": [],
         "only_b": []}
    ]  # fmt: skip


def test_paired_says_which_seeds_have_no_partner(store_truth):
    # with --include-unfinished, lamarck,novelty also has the interrupted run of seed 102
    res = _run(store_truth, "paired", "--include-unfinished", "--a", "lamarck,novelty", "--b",
               "lamarck,no-novelty")  # fmt: skip
    assert res.exit_code == 0, res.output
    assert res.stderr.count("lamarck,novelty vs lamarck,no-novelty: 1 seed only in a") == 1
    doc = json.loads(_run(store_truth, "paired", "--include-unfinished", "--json").stdout)
    assert doc["pairs"][2]["only_b"] == [102]  # lamarck,no-novelty vs lamarck,novelty


def test_paired_without_arguments_runs_both_tests_of_the_four_comparisons(store_truth):
    res = _run(store_truth, "paired")
    assert res.exit_code == 0, res.output
    rows = [ln for ln in res.stdout.splitlines()[1:] if "novelty" in ln]
    assert len(rows) == 8
    assert "paired t" in rows[0] and "Wilcoxon W+" in rows[1]
    assert _run(store_truth, "paired", "--a", "darwin,novelty").exit_code == 2


def test_summary_json_has_effects_for_every_row(store_truth):
    doc = json.loads(_run(store_truth, "summary", "--json").stdout)
    names = [t["effect_name"] for t in doc["tests"]]
    assert names == (
        ["hedges-g"] * 4
        + ["rank-biserial"] * 10
        + ["cohens-dz", "rank-biserial"] * 4
        # over runs: the halves of each condition paired, then the same half across conditions
        + ["cohens-dz"] * 4
        + ["hedges-g"] * 4
    )
    table = _run(store_truth, "summary").stdout
    assert "effect [95% CI]" in table and "paired t" in table and "Wilcoxon W+" in table


def _power(*args):
    return runner.invoke(app, ["stats", "power", *args])


def test_power_with_n_gives_the_detectable_effect():
    res = _power("--n", "5", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["solved"] == "effect" and doc["design"] == "independent" and doc["n"] == 5
    assert doc["effect"] == pytest.approx(2.024440145655355, rel=1e-6)  # statsmodels
    assert doc["power"] == pytest.approx(0.8)
    table = _power("--n", "5", "--paired").stdout
    assert "smallest effect detectable with power 0.8" in table and "1.682" in table


def test_power_with_an_effect_gives_the_runs_needed():
    doc = json.loads(_power("--effect", "0.5", "--json").stdout)
    assert (doc["solved"], doc["n"]) == ("n", 64)
    assert doc["power"] == pytest.approx(0.8014596, abs=1e-7)
    assert json.loads(_power("--effect", "0.5", "--paired", "--json").stdout)["n"] == 34
    both = json.loads(_power("--effect", "1", "--n", "5", "--json").stdout)
    assert both["solved"] == "power" and both["target_power"] is None
    assert both["power"] == pytest.approx(0.2862954933805976, rel=1e-9)  # statsmodels


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((), "error: give --n (runs per condition) for the detectable effect"),
        (("--n", "1"), "error: --n must be at least 2 runs, got 1"),
        (("--effect", "-0.5"), "error: --effect must be a positive number"),
        (("--n", "5", "--power", "0.01"), "error: --power must be in (alpha, 1)"),
        (("--n", "5", "--alpha", "0"), "error: --alpha must be in (0, 1), got 0.0"),
        (("--effect", "1e-5"), "error: effect 1e-05 needs more than"),
    ],
)
def test_power_usage_errors_are_exit_2(args, message):
    res = _power(*args)
    assert res.exit_code == 2
    assert res.stderr.startswith(message) and res.stderr.count("\n") == 1
