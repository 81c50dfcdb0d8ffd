"""Statistics pinned against SciPy on fixed numbers and against hand computation on tiny cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats as sps

from lamarckctl.analysis.stats import (
    cap_mask,
    difference_ci,
    mann_whitney,
    mean_ci,
    median_split,
    welch,
)

# Fixed numbers shaped like per-run final mean fitness (metres).
A = [1.12, 0.87, 1.45, 0.99, 1.30, 1.05, 0.78, 1.21]
B = [0.70, 0.95, 0.61, 0.88, 1.02, 0.55]


# -- Welch ----------------------------------------------------------------------------------------
def test_welch_matches_scipy_on_fixed_numbers():
    res = welch(A, B)
    ref = sps.ttest_ind(A, B, equal_var=False)
    assert res.t == pytest.approx(float(ref.statistic), rel=1e-12)
    assert res.p == pytest.approx(float(ref.pvalue), rel=1e-12)
    assert res.df == pytest.approx(float(ref.df), rel=1e-12)
    assert (res.n_a, res.n_b) == (8, 6)
    assert res.mean_a == pytest.approx(np.mean(A))
    assert res.sd_b == pytest.approx(np.std(B, ddof=1))
    assert res.computed and res.reason is None


def test_welch_by_hand_on_a_tiny_case():
    a, b = [1.0, 2.0, 3.0], [2.0, 4.0]
    # mean 2 and 3; s² 1 and 2; s²/n = 1/3 and 1.
    va, vb = 1.0 / 3.0, 1.0
    t = (2.0 - 3.0) / math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va**2 / 2 + vb**2 / 1)
    p = 2 * sps.t.sf(abs(t), df)
    res = welch(a, b)
    assert res.t == pytest.approx(t, rel=1e-12)
    assert res.df == pytest.approx(df, rel=1e-12)  # = (16/9) / (1/18 + 1) = 32/19
    assert res.df == pytest.approx(32.0 / 19.0, rel=1e-12)
    assert res.p == pytest.approx(p, rel=1e-10)


def test_welch_sign_follows_the_order_of_groups():
    assert welch(A, B).t > 0
    assert welch(B, A).t == pytest.approx(-welch(A, B).t)
    assert welch(B, A).p == pytest.approx(welch(A, B).p)


@pytest.mark.parametrize(("a", "b"), [([1.0], [1.0, 2.0]), ([1.0, 2.0], []), ([], [])])
def test_welch_with_too_few_values_is_not_computed(a, b):
    res = welch(a, b)
    assert not res.computed
    assert res.t is None and res.df is None and res.p is None
    assert "at least 2" in res.reason
    assert res.n_a == len(a) and res.n_b == len(b)


def test_welch_without_variance_is_not_computed():
    res = welch([1.0, 1.0], [2.0, 2.0, 2.0])
    assert not res.computed
    assert "varies" in res.reason
    assert res.mean_a == 1.0 and res.mean_b == 2.0


def test_welch_refuses_nan():
    with pytest.raises(ValueError, match="NaN"):
        welch([1.0, float("nan")], [1.0, 2.0])


# -- Mann–Whitney ---------------------------------------------------------------------------------
def _u_by_counting(a, b):
    return sum((x > y) + 0.5 * (x == y) for x in a for y in b)


def test_mann_whitney_matches_scipy_on_fixed_numbers():
    res = mann_whitney(A, B)
    ref = sps.mannwhitneyu(A, B, alternative="two-sided")
    assert res.u == float(ref.statistic)
    assert res.p == pytest.approx(float(ref.pvalue), rel=1e-12)
    assert res.rank_biserial == pytest.approx(2 * res.u / (8 * 6) - 1)
    assert res.median_a == pytest.approx(np.median(A))


def test_mann_whitney_by_hand_on_a_tiny_case():
    a, b = [1.0, 2.0, 3.0, 3.0], [3.0, 5.0, 6.0]
    # pairs a > b: none; ties: the two 3s with b's 3 -> U = 1.
    assert _u_by_counting(a, b) == 1.0
    res = mann_whitney(a, b)
    assert res.u == 1.0
    assert res.rank_biserial == pytest.approx(2 * 1 / 12 - 1)
    # With ties SciPy uses the normal approximation with tie and continuity corrections.
    n1, n2 = 4, 3
    ranks = sps.rankdata(a + b)
    tie_counts = np.unique(ranks, return_counts=True)[1]
    n = n1 + n2
    sigma = math.sqrt(n1 * n2 / 12 * ((n + 1) - (tie_counts**3 - tie_counts).sum() / (n * (n - 1))))
    z = (abs(1.0 - n1 * n2 / 2) - 0.5) / sigma
    assert res.p == pytest.approx(2 * sps.norm.sf(z), rel=1e-12)


def test_mann_whitney_exact_small_case_by_enumeration():
    # No ties, tiny n -> exact distribution: P(U <= 0) = 1 / C(5, 2) = 0.1; two-sided 0.2.
    res = mann_whitney([1.0, 2.0, 3.0], [4.0, 5.0])
    assert res.u == 0.0
    assert res.p == pytest.approx(0.2)
    assert res.rank_biserial == -1.0


def test_mann_whitney_all_ties_gives_p_one():
    res = mann_whitney([0.0, 0.0, 0.0], [0.0, 0.0])
    assert res.u == 3.0 and res.p == 1.0 and res.rank_biserial == 0.0


def test_mann_whitney_empty_group_is_not_computed():
    res = mann_whitney([], [1.0, 2.0])
    assert not res.computed
    assert res.n_a == 0 and res.n_b == 2 and "at least 1" in res.reason


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.integers(-5, 5), min_size=1, max_size=12),
    st.lists(st.integers(-5, 5), min_size=1, max_size=12),
)
def test_mann_whitney_u_counts_pairs(a, b):
    res = mann_whitney([float(x) for x in a], [float(y) for y in b])
    assert res.u == pytest.approx(_u_by_counting(a, b))
    assert -1.0 <= res.rank_biserial <= 1.0
    assert 0.0 <= res.p <= 1.0


# -- confidence bands -----------------------------------------------------------------------------
def test_mean_ci_by_hand():
    x = np.array([[1.0, 10.0], [2.0, 10.0], [3.0, np.nan]])
    band = mean_ci(x)
    assert band.n.tolist() == [3, 2]
    assert band.mean.tolist() == [2.0, 10.0]
    half = sps.t.ppf(0.975, 2) * 1.0 / math.sqrt(3)  # s = 1
    assert band.low[0] == pytest.approx(2.0 - half)
    assert band.high[0] == pytest.approx(2.0 + half)
    assert band.low[1] == band.high[1] == 10.0  # no spread


def test_mean_ci_matches_scipy_interval():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(7, 4))
    band = mean_ci(x, level=0.9)
    for j in range(4):
        lo, hi = sps.t.interval(0.9, 6, loc=x[:, j].mean(), scale=sps.sem(x[:, j]))
        assert band.low[j] == pytest.approx(lo) and band.high[j] == pytest.approx(hi)


def test_mean_ci_with_one_value_has_no_band():
    band = mean_ci(np.array([[1.0, 2.0], [np.nan, 4.0]]))
    assert band.mean[0] == 1.0 and math.isnan(band.low[0]) and math.isnan(band.high[0])
    assert band.n.tolist() == [1, 2]


def test_mean_ci_column_with_no_values_is_nan():
    band = mean_ci(np.array([[np.nan, 1.0]]))
    assert math.isnan(band.mean[0]) and band.n[0] == 0


def test_mean_ci_rejects_bad_level():
    with pytest.raises(ValueError, match="level"):
        mean_ci(np.ones((2, 2)), level=1.5)


def test_difference_ci_uses_the_welch_interval():
    a = np.array([[1.12], [0.87], [1.45], [0.99]])
    b = np.array([[0.70], [0.95], [0.61]])
    band = difference_ci(a, b)
    res = welch(a[:, 0], b[:, 0])
    diff = a.mean() - b.mean()
    se = math.sqrt(a.var(ddof=1) / 4 + b.var(ddof=1) / 3)
    half = sps.t.ppf(0.975, res.df) * se
    assert band.mean[0] == pytest.approx(diff)
    assert band.low[0] == pytest.approx(diff - half)
    assert band.high[0] == pytest.approx(diff + half)
    assert band.n[0] == 7


# -- similarity split and cap ---------------------------------------------------------------------
def test_median_split_puts_ties_with_the_more_similar_group():
    median, more = median_split([0.0, 0.0, 0.0, 0.2, 0.5])
    assert median == 0.0
    assert more.tolist() == [True, True, True, False, False]
    median, more = median_split([0.4, 0.1, 0.3, 0.2])
    assert median == pytest.approx(0.25)
    assert more.tolist() == [False, True, False, True]


def test_median_split_needs_values():
    with pytest.raises(ValueError, match="at least one"):
        median_split([])


def test_cap_mask_keeps_values_not_above_the_cap():
    assert cap_mask([0.5, 1.0, 1.5], 1.0).tolist() == [True, True, False]
