"""The strategy parameters of CMA-ES, computed exactly as the reference library does (SPEC §5).

:class:`StrategyParams` holds the recombination weights (with the negative weights of active
CMA), the learning rates c1, c_mu, c_c, c_sigma, the damping d_sigma and E||N(0, I)|| for a
dimension and population size. The formulas and their equation numbers follow Hansen's CMA-ES
tutorial (arXiv:1604.00772) in the form ``cmaes.CMA`` 0.13 implements them; a test pins every
value against the library's private attributes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["StrategyParams", "strategy_params", "eigen_interval", "EPS", "MIN_POPSIZE"]

#: Floor for eigenvalues and norms, as in ``cmaes`` (it replaces negative eigenvalues of C).
EPS = 1e-8
#: The smallest population the default constants allow: with fewer than 4 candidates there is
#: one parent, mu_eff = 1 and the rank-mu learning rate is 0, which the formulas divide by.
MIN_POPSIZE = 4


@dataclass(frozen=True, eq=False)
class StrategyParams:
    """Constants of one CMA-ES configuration (dimension ``n``, population ``popsize``).

    Attributes:
        n: search-space dimension.
        popsize: population size lambda.
        mu: number of parents, ``popsize // 2``.
        weights: recombination weights (popsize,): positive for the best mu (sum 1), negative
            for the rest (active CMA, eq. 53).
        mu_eff: variance-effective selection mass of the positive weights.
        c1: rank-one learning rate.
        cmu: rank-mu learning rate.
        cc: cumulation constant of the covariance path p_c (eq. 56).
        c_sigma: cumulation constant of the step-size path p_sigma (eq. 55).
        d_sigma: step-size damping (eq. 55).
        chi_n: E||N(0, I)|| approximation (p. 28).
    """

    n: int
    popsize: int
    mu: int
    weights: np.ndarray
    mu_eff: float
    c1: float
    cmu: float
    cc: float
    c_sigma: float
    d_sigma: float
    chi_n: float

    @property
    def weight_sum(self) -> float:
        """Sum of all weights, negative ones included (enters the decay factor of C, eq. 47)."""
        return float(np.sum(self.weights))


def strategy_params(n: int, popsize: int) -> StrategyParams:
    """The default CMA-ES constants for dimension ``n`` and population ``popsize``.

    Args:
        n: dimension, at least 1.
        popsize: population size, at least :data:`MIN_POPSIZE`.

    Raises:
        ValueError: for a dimension or population size out of range.
    """
    if n < 1:
        raise ValueError(f"dimension must be at least 1, got {n}")
    if popsize < MIN_POPSIZE:
        raise ValueError(f"popsize must be at least {MIN_POPSIZE}, got {popsize}")
    mu = popsize // 2
    # (eq. 49); the same Python-float loop as the library so the weights agree bit for bit.
    weights_prime = np.array(
        [math.log((popsize + 1) / 2) - math.log(i + 1) for i in range(popsize)]
    )
    mu_eff = float((np.sum(weights_prime[:mu]) ** 2) / np.sum(weights_prime[:mu] ** 2))
    mu_eff_minus = float((np.sum(weights_prime[mu:]) ** 2) / np.sum(weights_prime[mu:] ** 2))

    alpha_cov = 2
    c1 = alpha_cov / ((n + 1.3) ** 2 + mu_eff)
    cmu = min(
        1 - c1 - 1e-8,  # the library's guard for very large populations
        alpha_cov * (mu_eff - 2 + 1 / mu_eff) / ((n + 2) ** 2 + alpha_cov * mu_eff / 2),
    )
    min_alpha = min(
        1 + c1 / cmu,  # eq. 50
        1 + (2 * mu_eff_minus) / (mu_eff + 2),  # eq. 51
        (1 - c1 - cmu) / (n * cmu),  # eq. 52
    )
    # (eq. 53)
    positive_sum = np.sum(weights_prime[weights_prime > 0])
    negative_sum = np.sum(np.abs(weights_prime[weights_prime < 0]))
    weights = np.where(
        weights_prime >= 0,
        1 / positive_sum * weights_prime,
        min_alpha / negative_sum * weights_prime,
    )
    c_sigma = (mu_eff + 2) / (n + mu_eff + 5)
    d_sigma = 1 + 2 * max(0, math.sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
    cc = (4 + mu_eff / n) / (n + 4 + 2 * mu_eff / n)
    chi_n = math.sqrt(n) * (1.0 - (1.0 / (4.0 * n)) + 1.0 / (21.0 * (n**2)))
    weights.setflags(write=False)
    return StrategyParams(
        n=n,
        popsize=popsize,
        mu=mu,
        weights=weights,
        mu_eff=mu_eff,
        c1=float(c1),
        cmu=float(cmu),
        cc=float(cc),
        c_sigma=float(c_sigma),
        d_sigma=float(d_sigma),
        chi_n=float(chi_n),
    )


def eigen_interval(params: StrategyParams) -> int:
    """Generations between eigendecompositions in ``lazy`` mode (SPEC §5).

    ``max(1, floor(1 / (10 n (c1 + c_mu))))``: the rule of Hansen's tutorial (section B.2),
    which keeps the decomposition's cost at O(n^2) per generation on average. About 21 at
    n = 2172 and popsize 20.
    """
    return max(1, math.floor(1.0 / (10.0 * params.n * (params.c1 + params.cmu))))
