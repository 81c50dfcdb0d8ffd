"""studies/transfer/stats.py on synthetic data whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as st

from studies.transfer.stats import cluster_mean, cluster_slope, detectable


def _clustered(rng, g, m, mean, donor_sd, child_sd):
    donors = np.repeat(np.arange(g), m)
    y = mean + rng.normal(0, donor_sd, g)[donors] + rng.normal(0, child_sd, g * m)
    return y, donors


def test_balanced_clusters_give_the_t_test_of_the_donor_means():
    rng = np.random.default_rng(1)
    y, donors = _clustered(rng, 12, 4, 0.05, 0.1, 0.05)
    est = cluster_mean(y, donors, np.random.default_rng(0))
    means = y.reshape(12, 4).mean(axis=1)
    ref = st.ttest_1samp(means, 0.0)
    assert est.value == pytest.approx(means.mean())
    assert est.se == pytest.approx(means.std(ddof=1) / np.sqrt(12))
    assert est.p == pytest.approx(ref.pvalue)
    assert (est.n, est.g) == (48, 12)


def test_one_child_per_donor_is_the_ordinary_t_test():
    y = np.random.default_rng(2).normal(0.1, 1.0, 30)
    est = cluster_mean(y, list(range(30)), np.random.default_rng(0))
    assert est.p == pytest.approx(st.ttest_1samp(y, 0.0).pvalue)


def test_the_interval_is_clustered_not_per_child():
    # Donor effects dominate: 40 children of 10 donors carry about 10 observations' worth.
    rng = np.random.default_rng(3)
    y, donors = _clustered(rng, 10, 40, 0.0, 1.0, 0.01)
    est = cluster_mean(y, donors, np.random.default_rng(0))
    naive_half = 1.96 * y.std(ddof=1) / np.sqrt(y.size)
    assert (est.hi - est.lo) / 2 > 4 * naive_half
    # And the bootstrap agrees with the CR1 standard error to within bootstrap noise
    # (the percentile interval of 10 donors is a little narrower than t's).
    assert (est.hi - est.lo) / 2 == pytest.approx(1.96 * est.se, rel=0.3)


def test_clustered_intervals_cover_and_naive_ones_do_not():
    # 200 campaigns of 12 donors x 4 children, true mean 0.03, strong donor effects: the
    # clustered 95 % interval covers about 95 % of the time (small-G bootstrap a bit less),
    # an interval that treats the 48 children as independent far less often.
    rng = np.random.default_rng(4)
    covered = naive = 0
    for _ in range(200):
        y, donors = _clustered(rng, 12, 4, 0.03, 0.05, 0.01)
        est = cluster_mean(y, donors, rng, n_boot=1000)
        covered += est.lo <= 0.03 <= est.hi
        half = 1.96 * y.std(ddof=1) / np.sqrt(y.size)
        naive += abs(y.mean() - 0.03) <= half
    assert covered >= 0.86 * 200
    assert naive < 0.75 * 200


def test_a_proportion_is_a_mean_of_flags():
    flags = [1, 0, 0, 1, 1, 1, 0, 0]
    est = cluster_mean(flags, [0, 0, 1, 1, 2, 2, 3, 3], np.random.default_rng(0))
    assert est.value == 0.5
    assert 0.0 <= est.lo <= 0.5 <= est.hi <= 1.0


def test_identical_values_have_a_point_interval():
    est = cluster_mean([0.2] * 6, [0, 0, 1, 1, 2, 2], np.random.default_rng(0))
    assert (est.lo, est.value, est.hi, est.se) == pytest.approx((0.2, 0.2, 0.2, 0.0))
    assert est.p is not None and est.p < 1e-12 and not est.spans_zero


def test_the_slope_of_an_exact_line_is_exact():
    x = np.linspace(0.0, 0.8, 20)
    y = 0.1 - 0.2 * x
    est, intercept = cluster_slope(x, y, np.arange(20) // 4, np.random.default_rng(0))
    assert est.value == pytest.approx(-0.2)
    assert intercept == pytest.approx(0.1)
    assert est.lo == pytest.approx(-0.2) and est.hi == pytest.approx(-0.2)
    assert est.se == pytest.approx(0.0, abs=1e-12)


def test_a_slope_is_found_and_its_interval_covers_the_truth():
    rng = np.random.default_rng(5)
    hits = 0
    for _ in range(100):
        donors = np.repeat(np.arange(40), 4)
        x = rng.uniform(0, 0.8, 160)
        y = 0.02 - 0.05 * x + rng.normal(0, 0.02, 40)[donors] + rng.normal(0, 0.01, 160)
        est, _ = cluster_slope(x, y, donors, rng, n_boot=1000)
        hits += est.lo <= -0.05 <= est.hi
    assert hits >= 88
    # The last campaign: the slope is clearly negative and the test says so.
    assert est.hi < 0 and est.p is not None and est.p < 0.01


def test_a_slope_needs_varying_x():
    with pytest.raises(ValueError, match="does not vary"):
        cluster_slope([0.3, 0.3, 0.3], [1.0, 2.0, 3.0], [0, 1, 2], np.random.default_rng(0))


def test_the_detectable_effect_is_the_power_calculation():
    from lamarckctl.analysis.power import power

    # For one child per donor the effect in SD units (d = mde / sd) has power 0.8 with the
    # exact noncentral-t power (to the normal approximation's accuracy).
    mde = detectable(1.0 / np.sqrt(40), 40)
    assert mde is not None
    assert power(mde, 40, paired=True) == pytest.approx(0.8, abs=0.01)
    assert detectable(0.1, 1) is None
