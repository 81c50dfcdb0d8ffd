"""The paper's comparisons on tidy data: groups, Welch pairs, similarity split, capping, summary."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as sps

from lamarckctl.analysis.comparisons import (
    PAPER_SIMILARITY,
    PAPER_WELCH,
    Group,
    capped_test,
    final_values,
    initial_fitness,
    mann_whitney_test,
    paper_welch,
    parse_group,
    similarity_median,
    welch_test,
)
from lamarckctl.analysis.conditions import CONDITIONS, Condition, parse_condition
from lamarckctl.analysis.curves import difference_bands, distance_bands, fitness_bands
from lamarckctl.analysis.summary import fmt, fmt_p, p_label, summarize
from lamarckctl.analysis.tidy import AnalysisData, Offspring, RunSeries
from lamarckctl.errors import ConfigError

L, LN = Condition("lamarck", False), Condition("lamarck", True)
D, DN = Condition("darwin", False), Condition("darwin", True)


# -- spelling -------------------------------------------------------------------------------------
@pytest.mark.parametrize("cond", CONDITIONS)
def test_condition_labels_round_trip(cond):
    assert parse_condition(cond.label) == cond
    assert parse_condition(cond.label.upper().replace(",", " , ")) == cond


def test_unknown_condition_names_it_and_lists_the_valid_ones():
    with pytest.raises(ConfigError) as info:
        parse_condition("lamarck,novel", "--a")
    msg = str(info.value)
    assert "'lamarck,novel'" in msg and "--a" in msg
    for cond in CONDITIONS:
        assert cond.label in msg


def test_groups_parse_their_similarity_suffix():
    assert parse_group("darwin,novelty:less") == Group(DN, "less")
    assert parse_group("darwin,novelty") == Group(DN, "all")
    assert Group(L, "more").label == "lamarck,no-novelty:more"
    with pytest.raises(ConfigError, match=":more, :less"):
        parse_group("darwin,novelty:most")


# -- Welch ----------------------------------------------------------------------------------------
def test_welch_test_uses_the_final_values_of_each_run(data):
    comp = welch_test(data, L, D)
    ref = sps.ttest_ind(
        data.series[L].final_mean_fitness, data.series[D].final_mean_fitness, equal_var=False
    )
    assert comp.result.p == pytest.approx(ref.pvalue)
    assert comp.result.n_a == 3 and comp.result.n_b == 3
    mx = welch_test(data, L, D, "final-max-fitness")
    assert mx.result.mean_a == pytest.approx(data.series[L].final_max_fitness.mean())


def test_final_values_rejects_an_unknown_metric(data):
    with pytest.raises(ConfigError, match="final-mean-fitness"):
        final_values(data, L, "best")


def test_paper_welch_pairs_are_the_four_comparisons_of_section_v(data):
    labels = [(a.label, b.label) for a, b in PAPER_WELCH]
    assert labels == [
        ("lamarck,no-novelty", "darwin,no-novelty"),
        ("lamarck,novelty", "darwin,novelty"),
        ("lamarck,no-novelty", "lamarck,novelty"),
        ("darwin,no-novelty", "darwin,novelty"),
    ]
    assert len(paper_welch(data)) == 4


def test_welch_with_one_run_is_na_not_a_crash(data):
    one = RunSeries(
        (1,), *(getattr(data.series[L], n)[:1] for n in
                ("mean_fitness", "max_fitness", "mean_distance",
                 "final_mean_fitness", "final_max_fitness"))
    )  # fmt: skip
    thin = AnalysisData("x", data.runs, {**data.series, L: one}, data.offspring)
    res = welch_test(thin, L, D).result
    assert res.n_a == 1 and res.p is None and "at least 2" in res.reason


# -- similarity -----------------------------------------------------------------------------------
def test_similarity_median_pools_every_condition(data):
    assert similarity_median(data) == pytest.approx(np.median(data.offspring.distance))


def test_similarity_groups_partition_a_condition(data):
    allv = initial_fitness(data, Group(L))
    more = initial_fitness(data, Group(L, "more"))
    less = initial_fitness(data, Group(L, "less"))
    assert more.size + less.size == allv.size
    med = similarity_median(data)
    off = data.offspring.of(L)
    assert more.size == int(np.sum(off.distance <= med))
    assert sorted(np.concatenate([more, less]).tolist()) == sorted(allv.tolist())


def test_mann_whitney_test_compares_the_right_values(data):
    comp = mann_whitney_test(data, Group(L, "more"), Group(L, "less"))
    med = similarity_median(data)
    off = data.offspring.of(L)
    ref = sps.mannwhitneyu(
        off.initial_fitness[off.distance <= med],
        off.initial_fitness[off.distance > med],
        alternative="two-sided",
    )
    assert comp.result.u == ref.statistic and comp.result.p == pytest.approx(ref.pvalue)
    assert comp.median_distance == med
    # The synthetic data gives closer offspring higher initial fitness.
    assert comp.result.rank_biserial > 0


def test_paper_similarity_tests_cover_within_and_across_conditions():
    labels = [(a.label, b.label) for a, b in PAPER_SIMILARITY]
    assert ("lamarck,no-novelty:more", "lamarck,no-novelty:less") in labels
    assert ("lamarck,no-novelty:more", "lamarck,novelty:more") in labels
    assert ("darwin,no-novelty:less", "darwin,novelty:less") in labels
    assert len(labels) == 8


# -- capped ---------------------------------------------------------------------------------------
def _offspring(rows):
    return Offspring.from_rows(rows)


def test_capped_comparison_drops_pure_offspring_above_the_novelty_maximum(data):
    li, lni = CONDITIONS.index(L), CONDITIONS.index(LN)
    rows = [
        # id, run, condition, generation, initial, fitness, distance
        (1, 1, li, 1, 0.9, 3.0, 0.1),  # above the cap: dropped
        (2, 1, li, 1, 0.8, 2.0, 0.1),  # equal to the cap: kept
        (3, 1, li, 1, 0.7, 1.0, 0.1),
        (4, 2, lni, 1, 0.1, 2.0, 0.1),
        (5, 2, lni, 1, 0.2, 1.5, 0.1),
    ]
    tiny = AnalysisData("x", data.runs, data.series, _offspring(rows))
    comp = capped_test(tiny, "lamarck")
    assert comp.cap == 2.0 and comp.n_dropped == 1
    assert comp.result.n_a == 2 and comp.result.n_b == 2
    # kept pure initial {0.8, 0.7} vs novelty {0.1, 0.2}: every pair favours pure.
    assert comp.result.u == 4.0 and comp.result.rank_biserial == 1.0


def test_capped_comparison_without_novelty_offspring_is_na(data):
    rows = [(1, 1, CONDITIONS.index(D), 1, 0.1, 0.5, 0.0)]
    tiny = AnalysisData("x", data.runs, data.series, _offspring(rows))
    comp = capped_test(tiny, "darwin")
    assert comp.cap is None and comp.result.p is None and "darwin,novelty" in comp.result.reason


# -- curves ---------------------------------------------------------------------------------------
def test_fitness_bands_are_means_over_runs(data):
    bands = fitness_bands(data)
    assert set(bands) == set(CONDITIONS)
    np.testing.assert_allclose(bands[L].mean, data.series[L].mean_fitness.mean(axis=0))
    assert np.all(bands[L].low <= bands[L].mean) and np.all(bands[L].high >= bands[L].mean)
    mx = fitness_bands(data, "max")
    np.testing.assert_allclose(mx[D].mean, data.series[D].max_fitness.mean(axis=0))


def test_difference_bands_are_pure_minus_novelty(data):
    bands = difference_bands(data)
    expected = data.series[L].mean_fitness.mean(axis=0) - data.series[LN].mean_fitness.mean(axis=0)
    np.testing.assert_allclose(bands["lamarck"].mean, expected)


def test_distance_bands_skip_generation_zero(data):
    bands = distance_bands(data)
    assert np.isnan(bands[L].mean[0])
    np.testing.assert_allclose(bands[L].mean[1:], data.series[L].mean_distance[:, 1:].mean(axis=0))


# -- summary --------------------------------------------------------------------------------------
def test_summary_has_every_test_in_the_papers_order(data):
    rows = summarize(data)
    assert [r.section for r in rows] == ["fitness"] * 4 + ["similarity"] * 8 + ["capped"] * 2
    assert rows[0].a == "lamarck,no-novelty" and rows[0].b == "darwin,no-novelty"
    assert rows[0].p == pytest.approx(welch_test(data, L, D).result.p)
    assert rows[-1].a == "lamarck,no-novelty (capped)" and "capped at" in rows[-1].note
    assert all(r.p is not None for r in rows)
    assert set(rows[0].to_dict()) >= {"n_a", "n_b", "p", "statistic"}


def test_fmt_shows_na_for_missing_values():
    assert fmt(None) == "n/a"
    assert fmt(0.0391234) == "0.03912"


def test_p_values_are_formatted_for_people():
    assert fmt_p(0.0391234) == "0.0391"
    assert fmt_p(3.21e-7) == "3.21e-07"
    assert fmt_p(0.0) == "< 1e-300"
    assert p_label(0.0) == "p < 1e-300" and p_label(0.5) == "p = 0.5" and p_label(None) == "p = n/a"
