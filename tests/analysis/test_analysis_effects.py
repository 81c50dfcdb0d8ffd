"""Effect sizes and their intervals: pinned against SciPy, hand formulas and defining equations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from lamarckctl.analysis.effects import (
    cohens_dz,
    hedges_correction,
    hedges_g,
    mean_difference,
    noncentral_t_interval,
    paired_mean_difference,
    rank_biserial,
    rank_biserial_paired,
)

# The fixed numbers of test_analysis_stats: per-run final mean fitness of two conditions.
A = [1.12, 0.87, 1.45, 0.99, 1.30, 1.05, 0.78, 1.21]
B = [0.70, 0.95, 0.61, 0.88, 1.02, 0.55]
Z975 = 1.959963984540054


# -- mean differences -----------------------------------------------------------------------------
def test_mean_difference_is_welchs_interval_as_scipy_gives_it():
    eff = mean_difference(A, B)
    ci = sps.ttest_ind(A, B, equal_var=False).confidence_interval(0.95)
    assert eff.name == "mean-difference" and eff.level == 0.95
    assert eff.value == pytest.approx(np.mean(A) - np.mean(B), rel=1e-12)
    assert eff.low == pytest.approx(float(ci.low), rel=1e-12)
    assert eff.high == pytest.approx(float(ci.high), rel=1e-12)
    ci90 = sps.ttest_ind(A, B, equal_var=False).confidence_interval(0.90)
    assert mean_difference(A, B, 0.90).low == pytest.approx(float(ci90.low), rel=1e-12)


def test_mean_difference_by_hand_on_a_tiny_case():
    # means 2 and 3, s²/n = 1/3 and 1, Welch df = 32/19 (see test_welch_by_hand_on_a_tiny_case)
    eff = mean_difference([1.0, 2.0, 3.0], [2.0, 4.0])
    half = sps.t.ppf(0.975, 32.0 / 19.0) * math.sqrt(1.0 / 3.0 + 1.0)
    assert (eff.value, eff.low, eff.high) == pytest.approx((-1.0, -1.0 - half, -1.0 + half))


def test_mean_difference_without_an_interval_keeps_its_value():
    eff = mean_difference([1.0], [2.0, 3.0])
    assert eff.value == pytest.approx(-1.5) and eff.low is None and "at least 2" in eff.reason
    assert not eff.computed
    assert mean_difference([], [1.0]).value is None
    assert "varies" in mean_difference([1.0, 1.0], [2.0, 2.0]).reason


def test_paired_mean_difference_is_the_paired_t_interval_as_scipy_gives_it():
    a, b = A[:6], B
    eff = paired_mean_difference(a, b)
    ci = sps.ttest_rel(a, b).confidence_interval(0.95)
    assert eff.value == pytest.approx(np.mean(np.subtract(a, b)), rel=1e-12)
    assert (eff.low, eff.high) == pytest.approx((float(ci.low), float(ci.high)), rel=1e-12)


def test_paired_mean_difference_needs_varying_differences():
    assert "at least 2 pairs" in paired_mean_difference([1.0], [0.0]).reason
    eff = paired_mean_difference([2.0, 3.0], [1.0, 2.0])
    assert eff.value == 1.0 and eff.low is None and "do not vary" in eff.reason
    with pytest.raises(ValueError, match="same length"):
        paired_mean_difference([1.0, 2.0], [1.0])


# -- the noncentral t interval --------------------------------------------------------------------
@pytest.mark.parametrize(("t", "df"), [(2.5, 12.0), (-0.7, 4.0), (0.0, 9.0), (9.0, 3.0)])
def test_noncentral_t_interval_solves_its_defining_equations(t, df):
    low, high = noncentral_t_interval(t, df, 0.95)
    assert sps.nct.cdf(t, df, low) == pytest.approx(0.975, abs=1e-9)
    assert sps.nct.cdf(t, df, high) == pytest.approx(0.025, abs=1e-9)
    assert low < t < high


def test_noncentral_t_interval_of_zero_is_symmetric():
    low, high = noncentral_t_interval(0.0, 9.0)
    assert low == pytest.approx(-high, rel=1e-9)


# -- Hedges' g ------------------------------------------------------------------------------------
def test_hedges_correction_is_the_exact_gamma_ratio():
    # J(4) = Γ(2) / (√2·Γ(3/2)) = 1 / (√2·√π/2) = √(2/π)
    assert hedges_correction(4) == pytest.approx(math.sqrt(2.0 / math.pi), rel=1e-12)
    assert hedges_correction(200) == pytest.approx(1 - 3 / (4 * 200 - 1), rel=1e-5)
    with pytest.raises(ValueError):
        hedges_correction(1.0)


def test_hedges_g_by_hand():
    na, nb = len(A), len(B)
    sp = math.sqrt(((na - 1) * np.var(A, ddof=1) + (nb - 1) * np.var(B, ddof=1)) / (na + nb - 2))
    d = (np.mean(A) - np.mean(B)) / sp
    j = math.gamma(6.0) / (math.sqrt(6.0) * math.gamma(5.5))  # df = 12
    eff = hedges_g(A, B)
    assert eff.name == "hedges-g"
    assert eff.value == pytest.approx(j * d, rel=1e-12)
    # d·√(n_a n_b/(n_a+n_b)) is the pooled (Student) t statistic
    t = sps.ttest_ind(A, B, equal_var=True).statistic
    assert d * math.sqrt(na * nb / (na + nb)) == pytest.approx(t, rel=1e-12)


def test_hedges_g_interval_is_the_noncentral_t_interval_of_delta():
    eff = hedges_g(A, B)
    scale = math.sqrt(1 / len(A) + 1 / len(B))
    t = float(sps.ttest_ind(A, B, equal_var=True).statistic)
    assert sps.nct.cdf(t, 12, eff.low / scale) == pytest.approx(0.975, abs=1e-9)
    assert sps.nct.cdf(t, 12, eff.high / scale) == pytest.approx(0.025, abs=1e-9)
    assert eff.low < eff.value < eff.high
    assert (eff.low, eff.high) == pytest.approx((0.24854, 2.66865), abs=1e-5)


def test_hedges_g_interval_approaches_hedges_and_olkins_normal_one_for_large_groups():
    rng = np.random.default_rng(0)
    a, b = rng.normal(0.5, 1.0, 400), rng.normal(0.0, 1.0, 300)
    eff = hedges_g(a, b)
    na, nb = a.size, b.size
    se = math.sqrt((na + nb) / (na * nb) + eff.value**2 / (2 * (na + nb)))
    assert eff.low == pytest.approx(eff.value - Z975 * se, abs=5e-3)
    assert eff.high == pytest.approx(eff.value + Z975 * se, abs=5e-3)


def test_hedges_g_swaps_sign_with_the_groups_and_narrows_with_the_level():
    ab, ba = hedges_g(A, B), hedges_g(B, A)
    assert ba.value == pytest.approx(-ab.value)
    assert (ba.low, ba.high) == pytest.approx((-ab.high, -ab.low), rel=1e-8)
    half = hedges_g(A, B, level=0.5)
    assert ab.low < half.low < half.value < half.high < ab.high


def test_hedges_g_not_computable():
    assert "at least 2" in hedges_g([1.0], [1.0, 2.0]).reason
    eff = hedges_g([1.0, 1.0], [2.0, 2.0])
    assert eff.value is None and "no spread" in eff.reason


def test_hedges_g_of_far_apart_groups_still_has_an_interval():
    eff = hedges_g([1.0, 2.0], [100.0, 101.0])  # t ≈ −140 with df 2
    assert eff.computed and eff.low < eff.value < eff.high < 0


def test_hedges_g_beyond_scipys_noncentral_t_has_no_interval_rather_than_a_wrong_one():
    eff = hedges_g([1.0, 1.0 + 1e-9], [0.0, 1e-9])  # t ≈ 1.4e9: SciPy's nct returns NaN
    assert eff.value > 1e8 and eff.low is None and "did not converge" in eff.reason


# -- d_z ------------------------------------------------------------------------------------------
def test_cohens_dz_is_t_over_root_n_with_its_noncentral_interval():
    a, b = A[:6], B
    eff = cohens_dz(a, b)
    res = sps.ttest_rel(a, b)
    assert eff.name == "cohens-dz"
    assert eff.value == pytest.approx(res.statistic / math.sqrt(6), rel=1e-12)
    assert sps.nct.cdf(res.statistic, 5, eff.low * math.sqrt(6)) == pytest.approx(0.975, abs=1e-9)
    assert sps.nct.cdf(res.statistic, 5, eff.high * math.sqrt(6)) == pytest.approx(0.025, abs=1e-9)


def test_cohens_dz_by_hand_on_a_tiny_case():
    # differences 1, 2, 4: mean 7/3, SD √(7/3)
    eff = cohens_dz([1.0, 2.0, 4.0], [0.0, 0.0, 0.0])
    assert eff.value == pytest.approx((7 / 3) / math.sqrt(7 / 3), rel=1e-12)


def test_cohens_dz_not_computable():
    assert "at least 2 pairs" in cohens_dz([1.0], [0.0]).reason
    assert "do not vary" in cohens_dz([1.0, 2.0], [0.0, 1.0]).reason


# -- rank-biserial --------------------------------------------------------------------------------
def test_rank_biserial_interval_by_hand():
    u, na, nb = 40.0, 8, 6
    eff = rank_biserial(u, na, nb)
    r = 2 * u / (na * nb) - 1
    se = math.sqrt((na + nb + 1) / (3 * na * nb))
    assert eff.value == pytest.approx(r)
    assert eff.low == pytest.approx(math.tanh(math.atanh(r) - Z975 * se), rel=1e-12)
    assert eff.high == pytest.approx(math.tanh(math.atanh(r) + Z975 * se), rel=1e-12)


def test_rank_biserial_paired_interval_by_hand():
    # 5 nonzero differences, W+ = 13 of 15: r = (13 − 2) / 15
    eff = rank_biserial_paired(13.0, 5)
    r = 11 / 15
    se = math.sqrt((2 * 125 + 3 * 25 + 5) / 6) / 15  # the effectsize package's form
    assert eff.value == pytest.approx(r)
    assert eff.low == pytest.approx(math.tanh(math.atanh(r) - Z975 * se), rel=1e-12)
    assert eff.high == pytest.approx(math.tanh(math.atanh(r) + Z975 * se), rel=1e-12)


def test_rank_biserial_at_one_has_no_interval():
    eff = rank_biserial_paired(15.0, 5)
    assert eff.value == 1.0 and eff.low is None and "±1" in eff.reason
    assert rank_biserial(0.0, 3, 2).value == -1.0 and rank_biserial(0.0, 3, 2).low is None
    assert rank_biserial(0.0, 0, 2).value is None
    assert rank_biserial_paired(0.0, 0).value is None
