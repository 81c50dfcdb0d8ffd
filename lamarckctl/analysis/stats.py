"""The statistics of the paper's analyses (SPEC §9), as pure functions on numbers.

Welch's t-test compares per-run final-generation fitness between conditions; the Mann–Whitney U
test compares initial fitness between groups of offspring; t-based confidence intervals give the
bands of the per-generation curves. Every function takes plain sequences or arrays and returns a
frozen value; none reads files, the clock or the environment.

A test that cannot be computed (too few values, no variance) is not an error: its result carries
``None`` for the statistic and p-value and a ``reason`` saying why, so that a summary table can
show "n/a" next to the group sizes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

__all__ = [
    "WelchResult",
    "MannWhitneyResult",
    "MeanBand",
    "welch",
    "mann_whitney",
    "mean_ci",
    "difference_ci",
    "median_split",
    "cap_mask",
    "nct_cdf",
]

ArrayLike = Sequence[float] | np.ndarray


def _values(x: ArrayLike, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float).ravel()
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} holds NaN or infinite values; drop them before testing")
    return arr


@dataclass(frozen=True)
class WelchResult:
    """Welch's two-sided t-test of two groups (unequal variances).

    Attributes:
        mean_a: mean of group a.
        mean_b: mean of group b.
        sd_a: sample standard deviation of a (ddof 1), None when n_a < 2.
        sd_b: sample standard deviation of b (ddof 1), None when n_b < 2.
        n_a: size of group a.
        n_b: size of group b.
        t: t statistic, positive when a's mean is larger; None when not computable.
        df: Welch–Satterthwaite degrees of freedom; None when not computable.
        p: two-sided p-value; None when not computable.
        reason: why the test could not be computed, else None.
    """

    mean_a: float | None
    mean_b: float | None
    sd_a: float | None
    sd_b: float | None
    n_a: int
    n_b: int
    t: float | None
    df: float | None
    p: float | None
    reason: str | None = None

    @property
    def computed(self) -> bool:
        """Whether t, df and p are available."""
        return self.p is not None


def welch(a: ArrayLike, b: ArrayLike) -> WelchResult:
    """Welch's t-test, two-sided, unequal variances (paper §IV: final-generation fitness).

    t = (mean_a − mean_b) / sqrt(s_a²/n_a + s_b²/n_b); df by Welch–Satterthwaite; the p-value is
    SciPy's ``ttest_ind(a, b, equal_var=False)``.

    Args:
        a: values of group a (one per run).
        b: values of group b (one per run).

    Returns:
        The result; with fewer than 2 values in a group, or no variance in either group, t, df
        and p are None and ``reason`` says why.

    Raises:
        ValueError: a value is NaN or infinite.
    """
    xa, xb = _values(a, "group a"), _values(b, "group b")
    na, nb = xa.size, xb.size
    mean_a = float(xa.mean()) if na else None
    mean_b = float(xb.mean()) if nb else None
    sd_a = float(xa.std(ddof=1)) if na >= 2 else None
    sd_b = float(xb.std(ddof=1)) if nb >= 2 else None

    def na_result(reason: str) -> WelchResult:
        return WelchResult(mean_a, mean_b, sd_a, sd_b, na, nb, None, None, None, reason)

    if na < 2 or nb < 2:
        return na_result(f"needs at least 2 values per group, got n_a={na}, n_b={nb}")
    va, vb = xa.var(ddof=1) / na, xb.var(ddof=1) / nb
    if va + vb == 0.0:
        return na_result("neither group varies, so t is undefined")
    res = sps.ttest_ind(xa, xb, equal_var=False)
    df = (va + vb) ** 2 / (va**2 / (na - 1) + vb**2 / (nb - 1))
    return WelchResult(
        mean_a, mean_b, sd_a, sd_b, na, nb, float(res.statistic), float(df), float(res.pvalue)
    )


@dataclass(frozen=True)
class MannWhitneyResult:
    """The two-sided Mann–Whitney U test of two groups.

    Attributes:
        n_a: size of group a.
        n_b: size of group b.
        median_a: median of a, None when a is empty.
        median_b: median of b, None when b is empty.
        u: U of group a: pairs (x in a, y in b) with x > y, plus half the ties; None when not
            computable. U of b is n_a·n_b − u.
        p: two-sided p-value (SciPy's ``mannwhitneyu``, method "auto": exact for small samples
            without ties, else normal approximation with tie and continuity corrections).
        rank_biserial: effect size 2·u/(n_a·n_b) − 1 in [−1, 1]; positive when a tends to be
            larger than b.
        reason: why the test could not be computed, else None.
    """

    n_a: int
    n_b: int
    median_a: float | None
    median_b: float | None
    u: float | None
    p: float | None
    rank_biserial: float | None
    reason: str | None = None

    @property
    def computed(self) -> bool:
        """Whether U and p are available."""
        return self.p is not None


def mann_whitney(a: ArrayLike, b: ArrayLike) -> MannWhitneyResult:
    """The Mann–Whitney U test, two-sided (paper §IV: initial fitness between groups).

    Args:
        a: values of group a (one per individual).
        b: values of group b.

    Returns:
        The result; with an empty group, U and p are None and ``reason`` says why. When every
        value of both groups is equal, p is 1 (no evidence of a difference).

    Raises:
        ValueError: a value is NaN or infinite.
    """
    xa, xb = _values(a, "group a"), _values(b, "group b")
    na, nb = xa.size, xb.size
    med_a = float(np.median(xa)) if na else None
    med_b = float(np.median(xb)) if nb else None
    if na == 0 or nb == 0:
        reason = f"needs at least 1 value per group, got n_a={na}, n_b={nb}"
        return MannWhitneyResult(na, nb, med_a, med_b, None, None, None, reason)
    res = sps.mannwhitneyu(xa, xb, alternative="two-sided", method="auto")
    u = float(res.statistic)
    p = float(res.pvalue)
    if math.isnan(p):
        # SciPy's normal approximation divides by a zero spread when all values tie.
        p = 1.0
    return MannWhitneyResult(na, nb, med_a, med_b, u, p, 2.0 * u / (na * nb) - 1.0)


@dataclass(frozen=True, eq=False)
class MeanBand:
    """A mean curve with its confidence band, one entry per x position.

    Attributes:
        mean: the mean at each position (k,); NaN where there are no values.
        low: lower band edge (k,); NaN where the band is undefined (n < 2).
        high: upper band edge (k,).
        n: number of values behind each mean (k,).
        level: confidence level of the band, e.g. 0.95.
    """

    mean: np.ndarray
    low: np.ndarray
    high: np.ndarray
    n: np.ndarray
    level: float


def _columns(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of a (runs, k) array with NaN gaps: mean, squared standard error, count."""
    x = np.asarray(values, dtype=float)
    if x.ndim != 2:
        raise ValueError(f"values must be a (runs, k) array, got shape {x.shape}")
    present = np.isfinite(x)
    n = present.sum(axis=0)
    filled = np.where(present, x, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, filled.sum(axis=0) / n, np.nan)
        dev2 = np.where(present, (filled - mean) ** 2, 0.0).sum(axis=0)
        se2 = np.where(n >= 2, dev2 / (n - 1) / n, np.nan)
    return mean, se2, n


def _half_width(se2: np.ndarray, df: np.ndarray, level: float) -> np.ndarray:
    """t_{(1+level)/2, df} * sqrt(se2), NaN where se2 or df is undefined."""
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be in (0, 1), got {level}")
    half = np.full(se2.shape, np.nan)
    ok = np.isfinite(se2) & np.isfinite(df) & (df > 0)
    half[ok] = sps.t.ppf(0.5 + level / 2.0, df[ok]) * np.sqrt(se2[ok])
    return half


def mean_ci(values: np.ndarray, level: float = 0.95) -> MeanBand:
    """Column-wise mean with a t-based confidence band: mean ± t_{(1+level)/2, n−1}·s/√n.

    Args:
        values: (runs, k) array; NaN marks a missing value (a run that has not reached that
            generation) and is left out of that column.
        level: confidence level in (0, 1).

    Returns:
        The band over the k columns; NaN edges where a column has fewer than 2 values.
    """
    mean, se2, n = _columns(values)
    half = _half_width(se2, (n - 1).astype(float), level)
    return MeanBand(mean=mean, low=mean - half, high=mean + half, n=n, level=level)


def difference_ci(a: np.ndarray, b: np.ndarray, level: float = 0.95) -> MeanBand:
    """Column-wise difference of means a − b with a Welch confidence band.

    The band is (mean_a − mean_b) ± t_{(1+level)/2, df}·sqrt(s_a²/n_a + s_b²/n_b), with the
    Welch–Satterthwaite df of each column; ``n`` is n_a + n_b.

    Args:
        a: (runs_a, k) array, NaN for missing values.
        b: (runs_b, k) array with the same k.
        level: confidence level in (0, 1).
    """
    mean_a, qa, na = _columns(a)
    mean_b, qb, nb = _columns(b)
    if mean_a.shape != mean_b.shape:
        raise ValueError(f"a and b need the same columns, got {mean_a.shape} and {mean_b.shape}")
    with np.errstate(invalid="ignore", divide="ignore"):
        df = (qa + qb) ** 2 / (qa**2 / (na - 1) + qb**2 / (nb - 1))
    half = _half_width(qa + qb, df, level)
    mean = mean_a - mean_b
    return MeanBand(mean=mean, low=mean - half, high=mean + half, n=na + nb, level=level)


def median_split(distances: ArrayLike) -> tuple[float, np.ndarray]:
    """Split values at their median: the paper's "more similar" / "less similar" groups.

    A value equal to the median counts as *more similar* (distance ≤ median), so with an odd
    count the median individual itself is in the more similar group, and a mass of identical
    distances (e.g. offspring that kept their donor's descriptors) stays together.

    Args:
        distances: parent–offspring descriptor distances, one per offspring (≥ 1 value).

    Returns:
        (median, more_similar) where ``more_similar`` is a boolean mask over ``distances``.
    """
    x = _values(distances, "distances")
    if x.size == 0:
        raise ValueError("median_split needs at least one distance")
    med = float(np.median(x))
    return med, x <= med


def cap_mask(fitness: ArrayLike, cap: float) -> np.ndarray:
    """Which individuals the capped comparison keeps: fitness ≤ cap (paper §V, last figure).

    Args:
        fitness: locomotion fitness of the pure-locomotion condition's individuals.
        cap: the maximum locomotion fitness of the matching novelty condition.

    Returns:
        A boolean mask, True where the individual is kept.
    """
    return _values(fitness, "fitness") <= float(cap)


def nct_cdf(x: float, df: float, nc: float) -> float:
    """P(T ≤ x) for T noncentral t with ``df`` degrees of freedom and noncentrality ``nc``.

    SciPy's ``nct.cdf``, except where it returns NaN: that happens only deep in a tail (x many
    units below or above nc, e.g. x = −4.3, df = 2, nc = 8, where the true value is below
    P(T < 0) = Φ(−8) ≈ 6e-16), so NaN is read as 0 below nc and as 1 above it.
    """
    value = float(sps.nct.cdf(x, df, nc))
    if math.isnan(value):
        return 0.0 if x < nc else 1.0
    return value
