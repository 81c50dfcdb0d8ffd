"""Paired t-test and Wilcoxon signed-rank test, pinned against SciPy and hand computation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats as sps

from lamarckctl.analysis.paired import paired_t, wilcoxon

# Per-seed final mean fitness of two conditions (seed i is pair i).
A = [1.12, 0.87, 1.45, 0.99, 1.30, 1.05, 0.78, 1.21]
B = [0.70, 0.95, 0.61, 0.88, 1.02, 0.55, 0.80, 1.00]


# -- paired t -------------------------------------------------------------------------------------
def test_paired_t_matches_scipy_on_fixed_numbers():
    res = paired_t(A, B)
    ref = sps.ttest_rel(A, B)
    assert res.t == pytest.approx(float(ref.statistic), rel=1e-12)
    assert res.p == pytest.approx(float(ref.pvalue), rel=1e-12)
    assert res.df == 7.0 and res.n == 8
    assert res.mean_diff == pytest.approx(np.mean(np.subtract(A, B)))
    assert res.sd_diff == pytest.approx(np.std(np.subtract(A, B), ddof=1))
    assert res.computed and res.reason is None


def test_paired_t_by_hand_on_a_tiny_case():
    # differences 1, 2, 4: mean 7/3, s² = 7/3, t = (7/3) / √(7/9) = √7
    res = paired_t([1.0, 2.0, 4.0], [0.0, 0.0, 0.0])
    assert res.t == pytest.approx(math.sqrt(7.0), rel=1e-12)
    assert res.p == pytest.approx(2 * sps.t.sf(math.sqrt(7.0), 2), rel=1e-10)


def test_paired_t_is_not_welch():
    # a shared per-seed offset is noise to Welch and cancels in the pairs
    offset = np.array([0.0, 5.0, -3.0, 8.0, 1.0])
    a, b = offset + [1.1, 1.0, 1.3, 1.2, 0.9], offset
    assert paired_t(a, b).p < 1e-3 < sps.ttest_ind(a, b, equal_var=False).pvalue


def test_paired_t_not_computable():
    res = paired_t([1.0], [2.0])
    assert not res.computed and "at least 2 pairs" in res.reason and res.mean_diff == -1.0
    res = paired_t([2.0, 3.0], [1.0, 2.0])
    assert res.t is None and "do not vary" in res.reason
    with pytest.raises(ValueError, match="same length"):
        paired_t([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="NaN"):
        paired_t([1.0, float("nan")], [1.0, 2.0])


# -- Wilcoxon -------------------------------------------------------------------------------------
def test_wilcoxon_matches_scipy_on_fixed_numbers():
    res = wilcoxon(A, B)
    ref = sps.wilcoxon(A, B, zero_method="wilcox", alternative="two-sided", method="exact")
    d = np.subtract(A, B)
    ranks = sps.rankdata(np.abs(d))
    assert res.w_plus == ranks[d > 0].sum()
    assert min(res.w_plus, 36 - res.w_plus) == float(ref.statistic)  # SciPy's two-sided W
    assert res.p == pytest.approx(float(ref.pvalue), rel=1e-12)
    assert res.method == "exact" and res.n == 8 and res.n_zero == 0
    assert res.median_a == pytest.approx(np.median(A))


def test_wilcoxon_exact_small_case_by_enumeration():
    # every one of 5 differences positive: W+ = 15, P(W+ = 15) = 1/32, two-sided 2/32
    res = wilcoxon([1.0, 2.0, 3.0, 4.0, 5.0], [0.5, 0.0, 0.0, 0.0, 0.0])
    assert res.w_plus == 15.0 and res.p == pytest.approx(0.0625)


def test_wilcoxon_drops_zero_differences():
    res = wilcoxon([1.0, 2.0, 3.0, 4.0, 5.0], [1.0, 0.0, 0.0, 0.0, 0.0])
    assert res.n == 5 and res.n_zero == 1 and res.n_used == 4
    assert res.w_plus == 10.0 and res.p == pytest.approx(2 / 16)  # 4 positive of 4
    assert res.method == "exact"


def test_wilcoxon_with_tied_differences_uses_the_normal_approximation():
    a, b = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [0.0, 1.0, 2.5, 4.5, 3.0, 5.0]  # |d| 1, 1, .5, .5, 2, 1
    res = wilcoxon(a, b)
    d = np.subtract(a, b)
    ranks = sps.rankdata(np.abs(d))
    w_plus = ranks[d > 0].sum()
    n = 6
    _, counts = np.unique(np.abs(d), return_counts=True)
    var = n * (n + 1) * (2 * n + 1) / 24 - (counts**3 - counts).sum() / 48
    z = (w_plus - n * (n + 1) / 4) / math.sqrt(var)
    assert res.method == "normal" and res.w_plus == w_plus
    assert res.p == pytest.approx(2 * sps.norm.sf(abs(z)), rel=1e-10)


def test_wilcoxon_not_computable():
    assert "every difference is zero" in wilcoxon([1.0, 2.0], [1.0, 2.0]).reason
    res = wilcoxon([1.0], [0.0])
    assert not res.computed and "at least 2 pairs" in res.reason


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(-50, 50).filter(bool), min_size=2, max_size=12, unique=True))
def test_wilcoxon_w_plus_counts_positive_walsh_averages(diffs):
    # With distinct nonzero |d|, W+ = #{i <= j : d_i + d_j > 0} (Tukey's Walsh averages).
    d = [x + 0.001 * i for i, x in enumerate(diffs)]  # break ties of |d| between x and −x
    res = wilcoxon(d, [0.0] * len(d))
    walsh = sum(d[i] + d[j] > 0 for i in range(len(d)) for j in range(i, len(d)))
    assert res.w_plus == walsh
    assert 0.0 <= res.p <= 1.0
