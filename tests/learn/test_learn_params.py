"""The fast engine's strategy constants equal those of ``cmaes.CMA``, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from cmaes import CMA

from lamarckctl.learn.params import eigen_interval, strategy_params


@pytest.mark.parametrize(("n", "popsize"), [(1, 4), (2, 6), (3, 5), (10, 20), (60, 20), (2172, 20)])
def test_constants_match_the_library(n: int, popsize: int) -> None:
    ref = CMA(mean=np.zeros(n), sigma=0.5, population_size=popsize)
    p = strategy_params(n, popsize)
    assert p.mu == ref._mu
    assert np.array_equal(p.weights, ref._weights)
    for ours, theirs in [
        (p.mu_eff, ref._mu_eff),
        (p.c1, ref._c1),
        (p.cmu, ref._cmu),
        (p.cc, ref._cc),
        (p.c_sigma, ref._c_sigma),
        (p.d_sigma, ref._d_sigma),
        (p.chi_n, ref._chi_n),
    ]:
        assert ours == theirs


def test_weights_are_active_and_positive_part_sums_to_one() -> None:
    p = strategy_params(100, 20)
    assert np.isclose(p.weights[: p.mu].sum(), 1.0)
    assert np.all(p.weights[p.mu :] < 0)
    assert p.weight_sum < 1.0


def test_lazy_interval_follows_the_tutorial_rule() -> None:
    # ~21 at the paper's largest controller (h = 12, P = 2172), 1 at small dimensions.
    assert eigen_interval(strategy_params(2172, 20)) == 21
    assert eigen_interval(strategy_params(10, 20)) == 1
    p = strategy_params(300, 20)
    assert eigen_interval(p) == int(np.floor(1 / (10 * 300 * (p.c1 + p.cmu))))


def test_rejects_bad_sizes() -> None:
    with pytest.raises(ValueError, match="popsize"):
        strategy_params(10, 3)
    with pytest.raises(ValueError, match="dimension"):
        strategy_params(0, 20)
