"""Statistics clustered by donor: means, proportions and slopes with their CIs (pure).

A donor's children share its body and its learned state, so they are not independent: every
estimate here treats the donor as the unit of resampling. The interval is a **cluster
bootstrap** (donors drawn with replacement, all of a drawn donor's children taken; percentile
interval); the p-value is the **cluster-robust** (CR1) t-test with G − 1 degrees of freedom
(G donors), the usual small-G choice (Cameron & Miller 2015, "A practitioner's guide to
cluster-robust inference", §VI). With one child per donor the mean's test is the ordinary
t-test and the slope's uses the heteroskedasticity-robust (HC1) standard error; with equal
numbers of children per donor the CR1 test of a mean is exactly the one-sample t-test of the
donors' means.

What a sample can detect (:func:`detectable`): the smallest true effect the two-sided test at
α = 0.05 finds with 80 % power, about ``(t_{1−α/2} + t_{0.8}) · SE`` with the estimate's
cluster-robust standard error and G − 1 degrees of freedom.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as st

__all__ = [
    "Estimate",
    "cluster_mean",
    "cluster_slope",
    "detectable",
    "N_BOOT",
]

#: Bootstrap replicates (the tables use a fixed generator, so their numbers regenerate exactly).
N_BOOT = 4000


@dataclass(frozen=True)
class Estimate:
    """An estimate with its cluster-bootstrap CI, its CR1 test and what the sample detects.

    Attributes:
        value: the estimate (a mean over children, or a slope).
        lo, hi: the percentile cluster-bootstrap interval at ``level``.
        se: the cluster-robust (CR1) standard error.
        p: the two-sided p of the CR1 t-test of value = 0 (G − 1 df); None when G < 2.
        mde: the smallest effect detectable with 80 % power at α = 0.05; None when G < 2.
        n: children.
        g: donors.
    """

    value: float
    lo: float
    hi: float
    se: float
    p: float | None
    mde: float | None
    n: int
    g: int

    @property
    def spans_zero(self) -> bool:
        """Whether the interval includes 0 (absence of evidence, not evidence of absence)."""
        return self.lo <= 0.0 <= self.hi


def _groups(clusters: Sequence[object]) -> tuple[np.ndarray, int]:
    labels: dict[object, int] = {}
    idx = np.array([labels.setdefault(c, len(labels)) for c in clusters], dtype=int)
    return idx, len(labels)


def detectable(se: float, g: int, alpha: float = 0.05, power: float = 0.8) -> float | None:
    """The smallest effect detectable with ``power`` by a two-sided test at ``alpha``.

    ``(t_{1−α/2, G−1} + t_{power, G−1}) · se``: the normal-approximation formula with
    Student's t for G − 1 degrees of freedom. None for fewer than 2 donors.
    """
    if g < 2 or not math.isfinite(se):
        return None
    df = g - 1
    return float((st.t.ppf(1 - alpha / 2, df) + st.t.ppf(power, df)) * se)


def _test(value: float, se: float, g: int) -> float | None:
    if g < 2:
        return None
    if se == 0.0:
        return 1.0 if value == 0.0 else 0.0
    return float(2 * st.t.sf(abs(value / se), g - 1))


def _percentile(reps: np.ndarray, level: float) -> tuple[float, float]:
    reps = reps[np.isfinite(reps)]
    if reps.size == 0:
        return math.nan, math.nan
    a = (1 - level) / 2
    lo, hi = np.quantile(reps, [a, 1 - a])
    return float(lo), float(hi)


def cluster_mean(
    values: Sequence[float],
    clusters: Sequence[object],
    rng: np.random.Generator,
    *,
    n_boot: int = N_BOOT,
    level: float = 0.95,
) -> Estimate:
    """The mean over children, clustered by donor (a proportion when the values are 0/1).

    Args:
        values: one value per child.
        clusters: the child's donor, one per value.
        rng: the bootstrap's generator.
        n_boot: bootstrap replicates.
        level: the interval's coverage.

    Raises:
        ValueError: no values, or lengths that differ.
    """
    y = np.asarray(values, dtype=float)
    if y.size == 0 or y.size != len(clusters):
        raise ValueError(f"need as many clusters as values (>= 1), got {len(clusters)}, {y.size}")
    idx, g = _groups(clusters)
    n = y.size
    mean = float(y.mean())
    # CR1: V = G/(G-1) * sum_g (sum_{i in g} e_i)^2 / n^2.
    sums_e = np.bincount(idx, weights=y - mean, minlength=g)
    se = math.sqrt(g / (g - 1) * float(np.sum(sums_e**2)) / n**2) if g > 1 else math.nan
    sums = np.bincount(idx, weights=y, minlength=g)
    counts = np.bincount(idx, minlength=g).astype(float)
    draw = rng.integers(g, size=(n_boot, g))
    reps = sums[draw].sum(axis=1) / counts[draw].sum(axis=1)
    lo, hi = _percentile(reps, level)
    return Estimate(mean, lo, hi, se, _test(mean, se, g), detectable(se, g), n, g)


def _slope_from_sums(
    n: np.ndarray, sx: np.ndarray, sy: np.ndarray, sxx: np.ndarray, sxy: np.ndarray
) -> np.ndarray:
    den = n * sxx - sx**2
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, (n * sxy - sx * sy) / np.where(den > 0, den, 1.0), np.nan)


def cluster_slope(
    x: Sequence[float],
    y: Sequence[float],
    clusters: Sequence[object],
    rng: np.random.Generator,
    *,
    n_boot: int = N_BOOT,
    level: float = 0.95,
) -> tuple[Estimate, float]:
    """The least-squares slope of ``y`` on ``x`` over children, clustered by donor.

    Returns:
        ``(slope, intercept)``: the slope as an :class:`Estimate` (CR1 sandwich SE, cluster
        bootstrap interval; replicates whose x do not vary are left out) and the intercept.

    Raises:
        ValueError: lengths that differ, or x that does not vary.
    """
    xs = np.asarray(x, dtype=float)
    ys = np.asarray(y, dtype=float)
    if not (xs.size == ys.size == len(clusters)) or xs.size < 2:
        raise ValueError("x, y and clusters need the same length, at least 2")
    if np.ptp(xs) == 0:
        raise ValueError("x does not vary: no slope")
    idx, g = _groups(clusters)
    n = xs.size
    xc = xs - xs.mean()
    slope = float(np.sum(xc * (ys - ys.mean())) / np.sum(xc**2))
    intercept = float(ys.mean() - slope * xs.mean())
    resid = ys - intercept - slope * xs
    # CR1 sandwich for the slope: (X'X)^-1 [sum_g X_g' e_g e_g' X_g] (X'X)^-1 * G/(G-1) *
    # (n-1)/(n-k), k = 2 parameters (Stata's small-sample factor).
    design = np.column_stack([np.ones(n), xs])
    bread = np.linalg.inv(design.T @ design)
    scores = np.zeros((g, 2))
    np.add.at(scores, idx, design * resid[:, None])
    meat = scores.T @ scores
    factor = g / (g - 1) * (n - 1) / (n - 2) if g > 1 and n > 2 else math.nan
    cov = bread @ meat @ bread * factor
    se = math.sqrt(cov[1, 1]) if math.isfinite(factor) else math.nan
    counts = np.bincount(idx, minlength=g).astype(float)
    sx = np.bincount(idx, weights=xs, minlength=g)
    sy = np.bincount(idx, weights=ys, minlength=g)
    sxx = np.bincount(idx, weights=xs * xs, minlength=g)
    sxy = np.bincount(idx, weights=xs * ys, minlength=g)
    draw = rng.integers(g, size=(n_boot, g))
    reps = _slope_from_sums(
        counts[draw].sum(1), sx[draw].sum(1), sy[draw].sum(1), sxx[draw].sum(1), sxy[draw].sum(1)
    )
    lo, hi = _percentile(reps, level)
    est = Estimate(slope, lo, hi, se, _test(slope, se, g), detectable(se, g), n, g)
    return est, intercept
