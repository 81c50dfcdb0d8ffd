"""The similarity tests with the run as the unit: one mean per run and group, against scipy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as sps

from lamarckctl.analysis.clustered import paper_similarity_by_run, run_means, run_means_test
from lamarckctl.analysis.comparisons import PAPER_SIMILARITY, Group, similarity_median
from lamarckctl.analysis.summary import summarize
from lamarckctl.conditions import ALL_CONDITIONS, parse_condition

L = parse_condition("lamarck,no-novelty")
LN = parse_condition("lamarck,novelty")


def _by_hand(data, group: Group) -> dict[int, float]:
    """Each run's mean initial fitness over its offspring in the group, row by row."""
    off = data.offspring
    median = similarity_median(data)
    sums: dict[int, list[float]] = {}
    for run, cond, init, dist in zip(
        off.run_id, off.condition, off.initial_fitness, off.distance, strict=True
    ):
        if ALL_CONDITIONS[int(cond)] != group.condition:
            continue
        if group.similarity == "more" and not dist <= median:
            continue
        if group.similarity == "less" and not dist > median:
            continue
        sums.setdefault(int(run), []).append(float(init))
    return {r: float(np.mean(v)) for r, v in sums.items()}


def _group(label: str) -> Group:
    condition, _, half = label.partition(":")
    return Group(parse_condition(condition), half or "all")


def test_run_means_average_each_runs_offspring_in_the_group(data):
    more = Group(L, "more")
    assert run_means(data, more, similarity_median(data)) == pytest.approx(_by_hand(data, more))
    assert len(run_means(data, more, similarity_median(data))) == 3  # one value per run


def test_halves_of_one_condition_are_paired_by_run(data):
    c = run_means_test(data, Group(L, "more"), Group(L, "less"))
    more, less = _by_hand(data, Group(L, "more")), _by_hand(data, Group(L, "less"))
    runs = sorted(more.keys() & less.keys())
    ref = sps.ttest_rel([more[r] for r in runs], [less[r] for r in runs])
    assert c.paired and c.t is not None and c.t.n == len(runs) == 3
    assert c.t.t == pytest.approx(ref.statistic) and c.t.p == pytest.approx(ref.pvalue)
    ci = ref.confidence_interval()
    assert (c.difference.low, c.difference.high) == pytest.approx((ci.low, ci.high))
    # far fewer units than offspring: the pooled Mann–Whitney sees dozens, this test 3 runs
    assert c.t.df == 2.0


def test_a_run_with_one_half_only_has_no_pair(data):
    from dataclasses import replace

    off = data.offspring
    lone = int(off.run_id[off.condition == ALL_CONDITIONS.index(L)][0])
    distance = np.where(off.run_id == lone, 0.0, off.distance)  # all its offspring "more"
    moved = replace(data, offspring=replace(off, distance=distance))
    c = run_means_test(moved, Group(L, "more"), Group(L, "less"))
    assert lone not in c.runs_a and c.runs_a == c.runs_b and c.t.n == 2
    more, less = _by_hand(moved, Group(L, "more")), _by_hand(moved, Group(L, "less"))
    assert lone in more and lone not in less
    pairs = [(more[r], less[r]) for r in sorted(less)]
    assert c.t.t == pytest.approx(sps.ttest_rel(*zip(*pairs, strict=True)).statistic)


def test_the_same_half_of_two_conditions_is_compared_over_runs_by_welch(data):
    c = run_means_test(data, Group(L, "more"), Group(LN, "more"))
    a, b = _by_hand(data, Group(L, "more")), _by_hand(data, Group(LN, "more"))
    ref = sps.ttest_ind(list(a.values()), list(b.values()), equal_var=False)
    assert not c.paired and c.welch is not None
    assert (c.welch.n_a, c.welch.n_b) == (3, 3)
    assert c.welch.t == pytest.approx(ref.statistic) and c.welch.p == pytest.approx(ref.pvalue)


def test_summary_carries_the_run_level_rows_after_the_paired_ones(data):
    rows = [r for r in summarize(data) if r.section == "similarity-runs"]
    assert [(r.a, r.b) for r in rows] == [(a.label, b.label) for a, b in PAPER_SIMILARITY]
    comps = paper_similarity_by_run(data)
    for row, comp in zip(rows, comps, strict=True):
        assert row.test == ("paired-t" if comp.paired else "welch")
        assert row.measure == "initial-fitness-run-mean"
        assert row.n_a == (comp.t.n if comp.t else comp.welch.n_a)
        a, b = _by_hand(data, _group(row.a)), _by_hand(data, _group(row.b))
        if comp.paired:
            want = np.mean([a[r] - b[r] for r in sorted(a.keys() & b.keys())])
        else:
            want = np.mean(list(a.values())) - np.mean(list(b.values()))
        assert row.difference == pytest.approx(want)
        assert row.p is not None
