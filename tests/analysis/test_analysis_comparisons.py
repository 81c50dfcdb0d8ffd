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
    paired_test,
    paper_paired,
    paper_welch,
    parse_group,
    seed_values,
    similarity_median,
    welch_test,
)
from lamarckctl.analysis.curves import difference_bands, distance_bands, fitness_bands
from lamarckctl.analysis.effects import hedges_g, mean_difference
from lamarckctl.analysis.summary import (
    fmt,
    fmt_ci,
    fmt_difference,
    fmt_effect,
    fmt_p,
    p_label,
    paired_rows,
    summarize,
)
from lamarckctl.analysis.tidy import AnalysisData, Offspring, RunSeries, RunSummary
from lamarckctl.conditions import CONDITIONS, Condition, parse_condition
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


def test_welch_comparison_carries_its_effects(data):
    comp = welch_test(data, L, D)
    xa, xb = data.series[L].final_mean_fitness, data.series[D].final_mean_fitness
    assert comp.difference == mean_difference(xa, xb)
    assert comp.effect == hedges_g(xa, xb)


# -- paired over seeds ----------------------------------------------------------------------------
def _by_seed(values: dict[Condition, list[tuple[int, float]]]) -> AnalysisData:
    """Tidy data with one generation column: condition -> [(seed, final mean fitness)]."""
    runs, series, run_id = [], {}, 0
    for cond in CONDITIONS:
        ids, finals = [], []
        for seed, value in values.get(cond, []):
            run_id += 1
            ids.append(run_id)
            finals.append(value)
            runs.append(RunSummary(run_id, cond, seed, "done", 0, 0))
        col = np.array(finals, dtype=float).reshape(-1, 1)
        series[cond] = RunSeries(tuple(ids), col, col, np.full_like(col, np.nan),
                                 col[:, 0], col[:, 0])  # fmt: skip
    return AnalysisData("x", tuple(runs), series, Offspring.from_rows([]))


def test_paired_test_pairs_runs_by_seed_not_by_row():
    tiny = _by_seed({
        L: [(7, 1.4), (3, 1.0), (5, 1.3), (9, 2.0), (11, float("nan"))],
        D: [(5, 1.0), (3, 0.8), (7, 1.0), (1, 0.2), (11, 0.5)],
    })  # fmt: skip
    comp = paired_test(tiny, L, D)
    assert comp.seeds == (3, 5, 7)  # 9 only in L; 1 only in D; 11 has no finite L value
    assert comp.only_a == (9,) and comp.only_b == (1, 11)
    assert comp.pairing_note == "1 seed only in a dropped, 2 seeds only in b dropped"
    a, b = [1.0, 1.3, 1.4], [0.8, 1.0, 1.0]
    ref = sps.ttest_rel(a, b)
    assert comp.t.n == 3 and comp.t.t == pytest.approx(ref.statistic, rel=1e-12)
    assert comp.t.p == pytest.approx(ref.pvalue, rel=1e-12)
    assert comp.wilcoxon.p == pytest.approx(sps.wilcoxon(a, b).pvalue)
    assert comp.wilcoxon.w_plus == 6.0 and comp.rank_effect.value == 1.0
    assert comp.difference.value == pytest.approx(np.mean(np.subtract(a, b)))
    assert comp.effect.value == pytest.approx(ref.statistic / np.sqrt(3))
    assert seed_values(tiny, L, "final-mean-fitness") == {7: 1.4, 3: 1.0, 5: 1.3, 9: 2.0}


def test_paired_test_with_one_shared_seed_is_na_not_a_crash():
    tiny = _by_seed({L: [(1, 1.0), (2, 2.0)], D: [(2, 1.0), (3, 0.0)]})
    comp = paired_test(tiny, L, D)
    assert comp.t.p is None and "at least 2 pairs" in comp.t.reason
    assert comp.wilcoxon.p is None and comp.effect.value is None
    t_row, w_row = paired_rows(comp)
    assert t_row.n_a == t_row.n_b == 1 and t_row.p is None
    assert t_row.note == "needs at least 2 pairs, got 1; 1 seed only in a dropped, " + (
        "1 seed only in b dropped"
    )
    assert w_row.statistic is None and fmt_effect(w_row) == "r n/a"


def test_paired_test_refuses_a_seed_twice_in_a_condition():
    tiny = _by_seed({L: [(1, 1.0), (1, 2.0)], D: [(1, 1.0)]})
    with pytest.raises(ValueError, match="seed 1"):
        paired_test(tiny, L, D)


def test_paper_paired_follows_the_welch_pairs(data):
    comps = paper_paired(data)
    assert [(c.a, c.b) for c in comps] == list(PAPER_WELCH)
    assert all(c.seeds == (100, 101, 102) and not c.only_a and not c.only_b for c in comps)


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
    assert [r.section for r in rows] == (
        ["fitness"] * 4
        + ["similarity"] * 8
        + ["capped"] * 2
        + ["paired"] * 8
        + ["similarity-runs"] * 8
    )
    assert rows[0].a == "lamarck,no-novelty" and rows[0].b == "darwin,no-novelty"
    assert rows[0].p == pytest.approx(welch_test(data, L, D).result.p)
    assert rows[13].a == "lamarck,no-novelty (capped)" and "capped at" in rows[13].note
    assert all(r.p is not None for r in rows)
    assert set(rows[0].to_dict()) >= {"n_a", "n_b", "p", "statistic"}


def test_summary_rows_carry_effects_with_intervals(data):
    rows = summarize(data)
    welch_row, mw_row, t_row, w_row = rows[0], rows[4], rows[14], rows[15]
    comp = welch_test(data, L, D)
    assert (welch_row.effect_name, welch_row.effect) == ("hedges-g", comp.effect.value)
    assert (welch_row.effect_low, welch_row.effect_high) == (comp.effect.low, comp.effect.high)
    assert welch_row.difference == comp.difference.value
    assert welch_row.difference_low == comp.difference.low
    assert mw_row.effect_name == "rank-biserial" and mw_row.difference is None
    assert mw_row.effect == mw_row.to_dict()["effect"]  # the key kept its meaning
    assert (t_row.test, w_row.test) == ("paired-t", "wilcoxon")
    assert (t_row.a, t_row.b) == ("lamarck,no-novelty", "darwin,no-novelty")
    ref = sps.ttest_rel(data.series[L].final_mean_fitness, data.series[D].final_mean_fitness)
    assert t_row.statistic == pytest.approx(ref.statistic) and t_row.df == 2.0
    assert t_row.effect_name == "cohens-dz" and w_row.effect_name == "rank-biserial"
    assert t_row.n_a == 3 and w_row.df is None and w_row.difference is None
    assert {"effect_name", "effect_low", "effect_high", "difference"} <= set(t_row.to_dict())


def test_effect_and_interval_formatting(data):
    row = summarize(data)[0]
    assert fmt_ci(0.12345, 2.5) == "[0.123, 2.5]" and fmt_ci(None, 1.0) == "n/a"
    assert fmt_effect(row) == f"g {fmt(row.effect, 3)} {fmt_ci(row.effect_low, row.effect_high)}"
    assert fmt_difference(row).startswith(fmt(row.difference, 3) + " [")
    assert fmt_difference(summarize(data)[4]) == "–"


def test_fmt_shows_na_for_missing_values():
    assert fmt(None) == "n/a"
    assert fmt(0.0391234) == "0.03912"


def test_p_values_are_formatted_for_people():
    assert fmt_p(0.0391234) == "0.0391"
    assert fmt_p(3.21e-7) == "3.21e-07"
    assert fmt_p(0.0) == "< 1e-300"
    assert p_label(0.0) == "p < 1e-300" and p_label(0.5) == "p = 0.5" and p_label(None) == "p = n/a"
