"""Effect sizes with confidence intervals, as pure functions on numbers.

Every test of the analysis reports how large a difference is, not only whether it is
significant:

- two independent groups (Welch's t-test): the mean difference a − b with Welch's interval, and
  Hedges' g with the exact interval of the standardized difference δ from the noncentral t
  distribution (Hedges & Olkin 1985, ch. 5; Steiger & Fouladi 1997);
- two paired groups (paired t-test): the mean difference with the t interval, and Cohen's d_z
  (mean difference / SD of the differences) with its noncentral-t interval;
- rank tests (Mann–Whitney U, Wilcoxon signed-rank): the rank-biserial correlation with a
  Fisher-z interval whose standard error is that of r under the null hypothesis (the
  ``effectsize`` R package's method).

Nothing here draws random numbers, so every interval is deterministic. An effect that cannot be
computed (too few values, no spread) is not an error: its :class:`Effect` carries ``None`` and a
``reason``, like the tests of :mod:`.stats`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize
from scipy import stats as sps

from lamarckctl.analysis.stats import ArrayLike, _values, nct_cdf

__all__ = [
    "MEAN_DIFFERENCE",
    "HEDGES_G",
    "COHENS_DZ",
    "RANK_BISERIAL",
    "Effect",
    "mean_difference",
    "hedges_g",
    "hedges_correction",
    "paired_mean_difference",
    "cohens_dz",
    "rank_biserial",
    "rank_biserial_paired",
    "noncentral_t_interval",
]

#: Effect names as they appear in tables and JSON.
MEAN_DIFFERENCE = "mean-difference"
HEDGES_G = "hedges-g"
COHENS_DZ = "cohens-dz"
RANK_BISERIAL = "rank-biserial"


@dataclass(frozen=True)
class Effect:
    """An effect size and its confidence interval.

    Attributes:
        name: ``mean-difference``, ``hedges-g``, ``cohens-dz`` or ``rank-biserial``.
        value: the estimate, positive when a tends to be larger than b; None when not computable.
        low: lower end of the interval; None when the interval is not computable.
        high: upper end of the interval.
        level: confidence level of the interval, e.g. 0.95.
        reason: why the value or the interval is missing, else None.
    """

    name: str
    value: float | None
    low: float | None
    high: float | None
    level: float = 0.95
    reason: str | None = None

    @property
    def computed(self) -> bool:
        """Whether the estimate and its interval are both available."""
        return self.value is not None and self.low is not None


def _check_level(level: float) -> float:
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be in (0, 1), got {level}")
    return float(level)


def _missing(name: str, level: float, reason: str, value: float | None = None) -> Effect:
    return Effect(name, value, None, None, level, reason)


# -- mean differences -----------------------------------------------------------------------------
def mean_difference(a: ArrayLike, b: ArrayLike, level: float = 0.95) -> Effect:
    """mean_a − mean_b with Welch's interval ± t_{(1+level)/2, df}·√(s_a²/n_a + s_b²/n_b).

    df is Welch–Satterthwaite's; the interval is SciPy's
    ``ttest_ind(a, b, equal_var=False).confidence_interval(level)``.

    Returns:
        The effect; without a value when a group is empty, without an interval when a group has
        fewer than 2 values or neither varies.
    """
    level = _check_level(level)
    xa, xb = _values(a, "group a"), _values(b, "group b")
    na, nb = xa.size, xb.size
    if na == 0 or nb == 0:
        return _missing(MEAN_DIFFERENCE, level, f"needs values in both groups, got {na} and {nb}")
    diff = float(xa.mean() - xb.mean())
    if na < 2 or nb < 2:
        reason = f"needs at least 2 values per group, got n_a={na}, n_b={nb}"
        return _missing(MEAN_DIFFERENCE, level, reason, diff)
    va, vb = xa.var(ddof=1) / na, xb.var(ddof=1) / nb
    if va + vb == 0.0:
        return _missing(MEAN_DIFFERENCE, level, "neither group varies", diff)
    df = (va + vb) ** 2 / (va**2 / (na - 1) + vb**2 / (nb - 1))
    half = float(sps.t.ppf(0.5 + level / 2.0, df) * math.sqrt(va + vb))
    return Effect(MEAN_DIFFERENCE, diff, diff - half, diff + half, level)


def paired_mean_difference(a: ArrayLike, b: ArrayLike, level: float = 0.95) -> Effect:
    """Mean of the paired differences a_i − b_i with the t interval ± t_{(1+level)/2, n−1}·s/√n.

    The interval is SciPy's ``ttest_rel(a, b).confidence_interval(level)``.

    Args:
        a: values of a, one per pair.
        b: values of b in the same order.
    """
    level = _check_level(level)
    d = _differences(a, b)
    n = d.size
    if n == 0:
        return _missing(MEAN_DIFFERENCE, level, "needs at least 1 pair, got 0")
    diff = float(d.mean())
    if n < 2:
        return _missing(MEAN_DIFFERENCE, level, f"needs at least 2 pairs, got {n}", diff)
    sd = float(d.std(ddof=1))
    if sd == 0.0:
        return _missing(MEAN_DIFFERENCE, level, "the differences do not vary", diff)
    half = float(sps.t.ppf(0.5 + level / 2.0, n - 1) * sd / math.sqrt(n))
    return Effect(MEAN_DIFFERENCE, diff, diff - half, diff + half, level)


def _differences(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    xa, xb = _values(a, "group a"), _values(b, "group b")
    if xa.shape != xb.shape:
        raise ValueError(f"paired groups need the same length, got {xa.size} and {xb.size}")
    return xa - xb


# -- standardized differences ---------------------------------------------------------------------
def noncentral_t_interval(t: float, df: float, level: float = 0.95) -> tuple[float, float] | None:
    """The interval of the noncentrality λ of a t statistic, by inverting its distribution.

    λ_low solves P(T ≤ t | λ) = (1+level)/2 and λ_high solves P(T ≤ t | λ) = (1−level)/2 for T
    noncentral t with ``df`` degrees of freedom (SciPy's ``nct``); P(T ≤ t | λ) falls as λ grows,
    so each has one root, found by bracketing and Brent's method.

    Returns:
        (λ_low, λ_high), or None where SciPy's noncentral t cannot be inverted (it returns NaN
        for |t| in the thousands and more, e.g. two groups of two runs each a millionth apart).
    """
    level = _check_level(level)
    upper, lower = 0.5 + level / 2.0, 0.5 - level / 2.0

    def root(target: float) -> float | None:
        def f(lam: float) -> float:
            return nct_cdf(t, df, lam) - target

        step = 2.0 + abs(t)
        lo, hi = t - step, t + step
        for _ in range(60):
            flo, fhi = f(lo), f(hi)
            if not (math.isfinite(flo) and math.isfinite(fhi)):
                return None
            if flo >= 0.0 >= fhi:
                lam = float(optimize.brentq(f, lo, hi, xtol=1e-12, rtol=1e-12))
                # A root of nct_cdf's stand-in for a NaN of SciPy's is no root at all.
                exact = float(sps.nct.cdf(t, df, lam))
                return lam if abs(exact - target) < 1e-6 else None
            step *= 2.0
            lo, hi = (lo - step, hi) if flo < 0.0 else (lo, hi + step)
        return None

    if math.isnan(float(sps.nct.cdf(t, df, t))):  # SciPy gives up this far out (|t| ≳ 1e6)
        return None
    low, high = root(upper), root(lower)
    if low is None or high is None:
        return None
    return low, high


def hedges_correction(df: float) -> float:
    """Hedges' exact small-sample correction J(df) = Γ(df/2) / (√(df/2)·Γ((df−1)/2)).

    J < 1 and J → 1 as df grows; ≈ 1 − 3/(4·df − 1) (Hedges & Olkin 1985, eq. 5.2.3).
    """
    if df <= 1.0:
        raise ValueError(f"df must be > 1, got {df}")
    return math.exp(math.lgamma(df / 2.0) - math.lgamma((df - 1.0) / 2.0)) / math.sqrt(df / 2.0)


def hedges_g(a: ArrayLike, b: ArrayLike, level: float = 0.95) -> Effect:
    """Hedges' g of two independent groups, with the noncentral-t interval of δ.

    d = (mean_a − mean_b) / s_p with the pooled SD s_p² = ((n_a−1)s_a² + (n_b−1)s_b²) /
    (n_a+n_b−2); g = J(n_a+n_b−2)·d (:func:`hedges_correction`), the unbiased estimate of the
    standardized difference δ. The interval is the exact interval of δ under normality and equal
    variances: the noncentrality interval (:func:`noncentral_t_interval`) of the pooled t
    statistic d/√(1/n_a + 1/n_b), times √(1/n_a + 1/n_b). It does not depend on J.

    Returns:
        The effect; with fewer than 2 values in a group, or no spread within the groups, value
        and interval are None and ``reason`` says why.
    """
    level = _check_level(level)
    xa, xb = _values(a, "group a"), _values(b, "group b")
    na, nb = xa.size, xb.size
    if na < 2 or nb < 2:
        reason = f"needs at least 2 values per group, got n_a={na}, n_b={nb}"
        return _missing(HEDGES_G, level, reason)
    df = na + nb - 2
    pooled = math.sqrt(((na - 1) * xa.var(ddof=1) + (nb - 1) * xb.var(ddof=1)) / df)
    if pooled == 0.0:
        return _missing(HEDGES_G, level, "no spread within the groups, so g is undefined")
    d = float(xa.mean() - xb.mean()) / pooled
    g = hedges_correction(df) * d
    scale = math.sqrt(1.0 / na + 1.0 / nb)
    lam = noncentral_t_interval(d / scale, df, level)
    if lam is None:
        return _missing(HEDGES_G, level, "the noncentral t interval did not converge", g)
    return Effect(HEDGES_G, g, lam[0] * scale, lam[1] * scale, level)


def cohens_dz(a: ArrayLike, b: ArrayLike, level: float = 0.95) -> Effect:
    """Cohen's d_z of paired values: mean(a − b) / SD(a − b), with its noncentral-t interval.

    d_z = t/√n for the paired t statistic t, and √n·d_z is noncentral t with n − 1 degrees of
    freedom and noncentrality √n·δ_z, so the interval is the noncentrality interval of t divided
    by √n. d_z is the effect the paired power analysis uses (:mod:`.power`); it is not
    bias-corrected.

    Args:
        a: values of a, one per pair.
        b: values of b in the same order.
    """
    level = _check_level(level)
    d = _differences(a, b)
    n = d.size
    if n < 2:
        return _missing(COHENS_DZ, level, f"needs at least 2 pairs, got {n}")
    sd = float(d.std(ddof=1))
    if sd == 0.0:
        return _missing(COHENS_DZ, level, "the differences do not vary, so d_z is undefined")
    dz = float(d.mean()) / sd
    lam = noncentral_t_interval(dz * math.sqrt(n), n - 1, level)
    if lam is None:
        return _missing(COHENS_DZ, level, "the noncentral t interval did not converge", dz)
    return Effect(COHENS_DZ, dz, lam[0] / math.sqrt(n), lam[1] / math.sqrt(n), level)


# -- rank-biserial correlations -------------------------------------------------------------------
def _fisher_z(r: float, se: float, level: float) -> Effect:
    if abs(r) >= 1.0:
        reason = (
            "r = ±1 (every pair points one way), where the Fisher-z interval collapses to a point"
        )
        return _missing(RANK_BISERIAL, level, reason, r)
    z = math.atanh(r)
    half = float(sps.norm.ppf(0.5 + level / 2.0)) * se
    return Effect(RANK_BISERIAL, r, math.tanh(z - half), math.tanh(z + half), level)


def rank_biserial(u: float, n_a: int, n_b: int, level: float = 0.95) -> Effect:
    """Rank-biserial r = 2U/(n_a·n_b) − 1 of a Mann–Whitney test, with a Fisher-z interval.

    tanh(atanh(r) ± z_{(1+level)/2}·se) with se = √((n_a + n_b + 1) / (3·n_a·n_b)), the standard
    deviation of r under the null hypothesis.

    Args:
        u: U of group a (pairs with a > b plus half the ties).
        n_a: size of group a.
        n_b: size of group b.
    """
    level = _check_level(level)
    if n_a < 1 or n_b < 1:
        return _missing(RANK_BISERIAL, level, f"needs values in both groups, got {n_a} and {n_b}")
    r = 2.0 * u / (n_a * n_b) - 1.0
    return _fisher_z(r, math.sqrt((n_a + n_b + 1) / (3.0 * n_a * n_b)), level)


def rank_biserial_paired(w_plus: float, n: int, level: float = 0.95) -> Effect:
    """Matched-pairs rank-biserial r = (W+ − W−)/(W+ + W−) (Kerby 2014), with a Fisher-z interval.

    W+ (W−) is the rank sum of the positive (negative) differences among the n nonzero ones, so
    W+ + W− = n(n+1)/2 and r = 4·W+/(n(n+1)) − 1. Interval: tanh(atanh(r) ± z·se) with
    se = √(2(2n+1) / (3n(n+1))), the null standard deviation of r.

    Args:
        w_plus: rank sum of the positive differences.
        n: number of nonzero differences.
    """
    level = _check_level(level)
    if n < 1:
        return _missing(RANK_BISERIAL, level, "needs at least 1 nonzero difference, got 0")
    r = 4.0 * w_plus / (n * (n + 1)) - 1.0
    return _fisher_z(r, math.sqrt(2.0 * (2 * n + 1) / (3.0 * n * (n + 1))), level)
