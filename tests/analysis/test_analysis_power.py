"""Power of the t-tests: pinned against textbook tables and statsmodels' values."""

from __future__ import annotations

import math

import pytest
from scipy import stats as sps

from lamarckctl.analysis.power import detectable_effect, power, runs_needed


# Cohen (1988) table 2.4.1 and G*Power: two-sided α = 0.05, power 0.8.
@pytest.mark.parametrize(("effect", "n"), [(0.2, 394), (0.5, 64), (0.8, 26), (1.2, 12)])
def test_runs_needed_per_group_matches_the_textbook(effect, n):
    assert runs_needed(effect) == n
    assert power(effect, n) >= 0.8 > power(effect, n - 1)


# G*Power, "means: difference from constant (matched pairs)", two-sided α = 0.05, power 0.8.
@pytest.mark.parametrize(("effect", "n"), [(0.2, 199), (0.5, 34), (0.8, 15)])
def test_runs_needed_paired_matches_the_textbook(effect, n):
    assert runs_needed(effect, paired=True) == n


def test_power_at_the_textbook_points():
    # G*Power's "actual power": 0.8014596 (d = 0.5, 64 per group), 0.8077775 (d_z = 0.5, n = 34)
    assert power(0.5, 64) == pytest.approx(0.8014596, abs=1e-7)
    assert power(0.5, 34, paired=True) == pytest.approx(0.8077775, abs=1e-7)


def test_power_by_hand_from_the_noncentral_t():
    # n = 5 per group, d = 1: df 8, λ = √2.5
    crit = sps.t.ppf(0.975, 8)
    expected = sps.nct.sf(crit, 8, math.sqrt(2.5)) + sps.nct.cdf(-crit, 8, math.sqrt(2.5))
    assert power(1.0, 5) == pytest.approx(expected, rel=1e-12)
    assert power(-1.0, 5) == power(1.0, 5)
    assert power(0.0, 5) == pytest.approx(0.05, rel=1e-12)


# statsmodels 0.15 TTestIndPower / TTestPower solve_power(power=0.8, alpha=0.05), which solves
# to about 1e-7 relative.
@pytest.mark.parametrize(
    ("n", "independent", "paired"),
    [(2, 5.653489341914222, 11.549889754978167), (3, 3.070892269599019, 3.264043552819638),
     (5, 2.024440145655355, 1.6819970833232674), (10, 1.324947368330822, 0.9960019107624178),
     (20, 0.9091290410935777, 0.6604416544380312)],
)  # fmt: skip
def test_detectable_effect_matches_statsmodels(n, independent, paired):
    assert detectable_effect(n) == pytest.approx(independent, rel=1e-6)
    assert detectable_effect(n, paired=True) == pytest.approx(paired, rel=1e-6)


@pytest.mark.parametrize("paired", [False, True])
def test_detectable_effect_has_the_power_asked_for(paired):
    for n in (2, 5, 30):
        d = detectable_effect(n, paired=paired, target=0.9, alpha=0.01)
        assert power(d, n, paired=paired, alpha=0.01) == pytest.approx(0.9, abs=1e-9)


def test_statsmodels_agrees_where_installed():
    smp = pytest.importorskip("statsmodels.stats.power")
    for n in (3, 7, 15):
        assert power(0.9, n) == pytest.approx(smp.TTestIndPower().power(0.9, n, 0.05), rel=1e-9)
        assert power(0.9, n, True) == pytest.approx(smp.TTestPower().power(0.9, n, 0.05), rel=1e-9)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: power(0.5, 1), "n must be at least 2"),
        (lambda: power(0.5, 5, alpha=1.5), "alpha must be in"),
        (lambda: detectable_effect(5, target=0.04), "power must be in"),
        (lambda: runs_needed(0.0), "nonzero"),
        (lambda: runs_needed(1e-5), "more than"),
    ],
)
def test_bad_arguments_are_value_errors(call, message):
    with pytest.raises(ValueError, match=message):
        call()
