"""Paired tests: the paired t-test and the Wilcoxon signed-rank test, as pure functions.

For a given seed every condition starts from the same initial population and shares every
random stream, so runs of two conditions with the same seed are pairs: a paired test compares
each seed's difference a_i − b_i with zero and removes the between-seed spread that Welch's test
(which the paper uses) counts as noise. Which runs are pairs is decided by
:func:`lamarckctl.analysis.comparisons.paired_test`; the functions here take two equally long
sequences, pair i being (a[i], b[i]).

As in :mod:`.stats`, a test that cannot be computed returns ``None`` for its statistic and
p-value and a ``reason``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

from lamarckctl.analysis.stats import ArrayLike, _values

__all__ = ["PairedTResult", "WilcoxonResult", "paired_t", "wilcoxon", "WILCOXON_EXACT_MAX"]

#: Up to this many nonzero differences without ties, the Wilcoxon p-value is exact.
WILCOXON_EXACT_MAX = 50


def _pairs(a: ArrayLike, b: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    xa, xb = _values(a, "group a"), _values(b, "group b")
    if xa.shape != xb.shape:
        raise ValueError(
            f"paired groups need the same length, got {xa.size} and {xb.size}; pair them first"
        )
    return xa, xb


@dataclass(frozen=True)
class PairedTResult:
    """The two-sided paired t-test of pairs (a_i, b_i).

    Attributes:
        n: number of pairs.
        mean_a: mean of a over the pairs; None without pairs.
        mean_b: mean of b over the pairs.
        mean_diff: mean of a_i − b_i.
        sd_diff: standard deviation of a_i − b_i (ddof 1); None when n < 2.
        t: mean_diff / (sd_diff/√n), positive when a is larger; None when not computable.
        df: n − 1; None when not computable.
        p: two-sided p-value; None when not computable.
        reason: why the test could not be computed, else None.
    """

    n: int
    mean_a: float | None
    mean_b: float | None
    mean_diff: float | None
    sd_diff: float | None
    t: float | None
    df: float | None
    p: float | None
    reason: str | None = None

    @property
    def computed(self) -> bool:
        """Whether t, df and p are available."""
        return self.p is not None


def paired_t(a: ArrayLike, b: ArrayLike) -> PairedTResult:
    """The paired t-test, two-sided: SciPy's ``ttest_rel(a, b)``.

    Args:
        a: values of a, one per pair.
        b: values of b, in the same order.

    Returns:
        The result; with fewer than 2 pairs, or differences that do not vary (all equal), t, df
        and p are None and ``reason`` says why.

    Raises:
        ValueError: a value is NaN or infinite, or a and b differ in length.
    """
    xa, xb = _pairs(a, b)
    n = xa.size
    d = xa - xb
    mean_a = float(xa.mean()) if n else None
    mean_b = float(xb.mean()) if n else None
    mean_d = float(d.mean()) if n else None
    sd_d = float(d.std(ddof=1)) if n >= 2 else None

    def na_result(reason: str) -> PairedTResult:
        return PairedTResult(n, mean_a, mean_b, mean_d, sd_d, None, None, None, reason)

    if n < 2:
        return na_result(f"needs at least 2 pairs, got {n}")
    if sd_d == 0.0:
        return na_result("the differences do not vary, so t is undefined")
    res = sps.ttest_rel(xa, xb)
    return PairedTResult(
        n, mean_a, mean_b, mean_d, sd_d, float(res.statistic), float(n - 1), float(res.pvalue)
    )


@dataclass(frozen=True)
class WilcoxonResult:
    """The two-sided Wilcoxon signed-rank test of pairs (a_i, b_i).

    Attributes:
        n: number of pairs.
        n_zero: pairs with a_i = b_i, dropped before ranking (zero_method "wilcox").
        median_a: median of a over the pairs; None without pairs.
        median_b: median of b over the pairs.
        w_plus: W+, the sum of the ranks of |a_i − b_i| over the positive differences (midranks
            for ties); W− = n'(n'+1)/2 − W+ with n' = n − n_zero. None when not computable.
        p: two-sided p-value; None when not computable.
        method: ``exact`` or ``normal`` (how p was computed); None when not computable.
        reason: why the test could not be computed, else None.
    """

    n: int
    n_zero: int
    median_a: float | None
    median_b: float | None
    w_plus: float | None
    p: float | None
    method: str | None
    reason: str | None = None

    @property
    def computed(self) -> bool:
        """Whether W+ and p are available."""
        return self.p is not None

    @property
    def n_used(self) -> int:
        """The number of nonzero differences the test ranks."""
        return self.n - self.n_zero


def wilcoxon(a: ArrayLike, b: ArrayLike) -> WilcoxonResult:
    """The Wilcoxon signed-rank test, two-sided, of the differences a_i − b_i.

    Zero differences are dropped before ranking (SciPy's ``zero_method="wilcox"``, Wilcoxon's
    original rule, as R's ``wilcox.test``). The p-value is SciPy's ``wilcoxon`` with
    ``method="exact"`` (the exact null distribution of W) when at most
    :data:`WILCOXON_EXACT_MAX` nonzero differences remain and no two |differences| tie, else
    ``method="asymptotic"`` (normal approximation with the tie correction, no continuity
    correction). The choice is made here, not by SciPy's ``"auto"``, whose rule changed between
    SciPy versions.

    Args:
        a: values of a, one per pair.
        b: values of b, in the same order.

    Returns:
        The result; with fewer than 2 pairs, or when every difference is zero, W+ and p are None
        and ``reason`` says why.

    Raises:
        ValueError: a value is NaN or infinite, or a and b differ in length.
    """
    xa, xb = _pairs(a, b)
    n = xa.size
    d = xa - xb
    nonzero = d[d != 0.0]
    n_zero = n - nonzero.size
    med_a = float(np.median(xa)) if n else None
    med_b = float(np.median(xb)) if n else None

    def na_result(reason: str) -> WilcoxonResult:
        return WilcoxonResult(n, n_zero, med_a, med_b, None, None, None, reason)

    if n < 2:
        return na_result(f"needs at least 2 pairs, got {n}")
    if nonzero.size == 0:
        return na_result("every difference is zero")
    ranks = sps.rankdata(np.abs(nonzero))
    w_plus = float(ranks[nonzero > 0].sum())
    ties = np.unique(np.abs(nonzero)).size < nonzero.size
    exact = nonzero.size <= WILCOXON_EXACT_MAX and not ties
    res = sps.wilcoxon(
        nonzero, zero_method="wilcox", alternative="two-sided",
        method="exact" if exact else "asymptotic",
    )  # fmt: skip
    method = "exact" if exact else "normal"
    return WilcoxonResult(n, n_zero, med_a, med_b, w_plus, float(res.pvalue), method)
