"""Statistical power of the t-tests, from the noncentral t distribution (pure functions).

How many runs per condition does the campaign need, and what can its runs detect? For a
two-sided t-test at level α, with T noncentral t of df degrees of freedom and noncentrality λ:

    power = P(T > t_{1−α/2, df}) + P(T < −t_{1−α/2, df})

- **independent** groups of n runs each (two-sample t, the paper's Welch comparisons): the
  effect is Cohen's d (or Hedges' g), df = 2(n − 1), λ = d·√(n/2). With equal n and equal
  variances Welch's test has the same df, so this is also its power (Cohen 1988, ch. 2).
- **paired** over n seeds (paired t): the effect is d_z = mean difference / SD of the
  differences, df = n − 1, λ = d_z·√n.

:func:`detectable_effect` inverts the power in the effect (Brent's method),
:func:`runs_needed` in n (the smallest n that reaches the power). Nothing here is random.
"""

from __future__ import annotations

import math

from scipy import optimize
from scipy import stats as sps

from lamarckctl.analysis.stats import nct_cdf

__all__ = ["DESIGNS", "power", "detectable_effect", "runs_needed"]

#: ``independent``: two groups of n runs each; ``paired``: n pairs of runs sharing a seed.
DESIGNS: tuple[str, ...] = ("independent", "paired")

#: :func:`runs_needed` gives up beyond this many runs per group.
MAX_RUNS = 10**7


def _check(alpha: float, paired: bool) -> None:
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must be in (0, 1), got {alpha}")
    if not isinstance(paired, bool):
        raise ValueError(f"paired must be True or False, got {paired!r}")


def _check_target(target: float, alpha: float) -> None:
    if not alpha < target < 1.0:
        raise ValueError(
            f"power must be in (alpha, 1) = ({alpha}, 1), got {target}: a test has power alpha "
            "at no effect"
        )


def _df_lambda(effect: float, n: float, paired: bool) -> tuple[float, float]:
    if paired:
        return n - 1.0, effect * math.sqrt(n)
    return 2.0 * (n - 1.0), effect * math.sqrt(n / 2.0)


def power(effect: float, n: int, paired: bool = False, alpha: float = 0.05) -> float:
    """The power of the two-sided t-test to detect ``effect`` with n runs per group (or pairs).

    Args:
        effect: standardized effect: Cohen's d / Hedges' g (independent) or d_z (paired); its
            sign does not matter.
        n: runs per group (independent) or pairs (paired), at least 2.
        paired: the paired design.
        alpha: two-sided significance level.

    Returns:
        The probability of p < alpha, in [alpha, 1).

    Raises:
        ValueError: n < 2, alpha outside (0, 1), or a non-finite effect.
    """
    _check(alpha, paired)
    if n < 2:
        raise ValueError(f"n must be at least 2, got {n}")
    if not math.isfinite(effect):
        raise ValueError(f"effect must be a finite number, got {effect}")
    df, lam = _df_lambda(abs(effect), float(n), paired)
    crit = float(sps.t.ppf(1.0 - alpha / 2.0, df))
    return (1.0 - nct_cdf(crit, df, lam)) + nct_cdf(-crit, df, lam)


def detectable_effect(
    n: int, paired: bool = False, alpha: float = 0.05, target: float = 0.8
) -> float:
    """The smallest standardized effect the two-sided t-test detects with power ``target``.

    Args:
        n: runs per group (independent) or pairs (paired), at least 2.
        paired: the paired design (the effect is then d_z).
        alpha: two-sided significance level.
        target: the power wanted, in (alpha, 1).

    Returns:
        d (independent) or d_z (paired) > 0 with power(d) = target, to about 1e-10.
    """
    _check(alpha, paired)
    _check_target(target, alpha)
    if n < 2:
        raise ValueError(f"n must be at least 2, got {n}")

    def gap(effect: float) -> float:
        return power(effect, n, paired, alpha) - target

    hi = 1.0
    while gap(hi) < 0.0:  # power rises to 1 with the effect, so this ends
        hi *= 2.0
    return float(optimize.brentq(gap, 0.0, hi, xtol=1e-12, rtol=1e-12))


def runs_needed(
    effect: float, paired: bool = False, alpha: float = 0.05, target: float = 0.8
) -> int:
    """The smallest n (runs per group, or pairs) whose two-sided t-test has power ≥ ``target``.

    Args:
        effect: standardized effect, d (independent) or d_z (paired), nonzero.
        paired: the paired design.
        alpha: two-sided significance level.
        target: the power wanted, in (alpha, 1).

    Returns:
        n ≥ 2; e.g. 64 per group for d = 0.5 and 26 for d = 0.8 (independent, α = 0.05, 80 %).

    Raises:
        ValueError: a zero or non-finite effect, or one so small that more than 10⁷ runs would be
            needed.
    """
    _check(alpha, paired)
    _check_target(target, alpha)
    if not math.isfinite(effect) or effect == 0.0:
        raise ValueError(f"effect must be a nonzero finite number, got {effect}")

    def enough(n: int) -> bool:
        return power(effect, n, paired, alpha) >= target

    if enough(2):
        return 2
    lo, hi = 2, 4  # invariant: not enough(lo), enough(hi) once found
    while not enough(hi):
        lo, hi = hi, hi * 2
        if hi > MAX_RUNS:
            raise ValueError(f"effect {effect} needs more than {MAX_RUNS} runs per group")
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if enough(mid) else (mid, hi)
    return hi
