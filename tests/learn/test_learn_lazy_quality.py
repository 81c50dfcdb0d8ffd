"""The lazy eigendecomposition optimises as well as decomposing every generation / ``cmaes``."""

from __future__ import annotations

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from lamarckctl.learn import default_state, learn


@pytest.fixture(autouse=True)
def _one_blas_thread():
    # The machine is shared; BLAS threads fighting over the cores only make these slower.
    with threadpool_limits(1):
        yield


def _sphere(x: np.ndarray) -> np.ndarray:
    return -np.sum(x**2, axis=1)


def _ellipsoid(n: int):
    scale = 10.0 ** (4.0 * np.arange(n) / (n - 1))  # condition number 1e4

    def f(x: np.ndarray) -> np.ndarray:
        return -np.sum(scale * x**2, axis=1)

    return f


def _log_f_final(
    fn, n: int, seed: int, budget: int, engine: str, eig_mode: str, sigma0: float = 0.5
) -> tuple:
    """log10 of the minimised value at the start mean and at the final mean."""
    m0 = np.random.default_rng(100 + seed).uniform(-1, 1, n)
    r = learn(fn, default_state(n, sigma0, mean=m0), rng=np.random.default_rng(seed),
              budget=budget, engine=engine, eig_mode=eig_mode)  # fmt: skip
    return np.log10(-fn(m0[None])[0]), np.log10(-fn(r.final_state.mean[None])[0])


def test_lazy_matches_every_on_the_sphere_at_n300() -> None:
    n, budget = 300, 2000
    start, lazy = _log_f_final(_sphere, n, 0, budget, "fast", "lazy")
    _, every = _log_f_final(_sphere, n, 0, budget, "fast", "every")
    assert start - every > 0.3  # learning made progress ...
    assert abs(lazy - every) < 0.3 * (start - every)  # ... and lazy made as much


@pytest.mark.slow
@pytest.mark.parametrize("function", ["sphere", "ellipsoid"])
def test_lazy_reaches_the_quality_of_cmaes_at_n250(function: str) -> None:
    n, budget, seeds = 250, 2000, range(3)
    fn = _sphere if function == "sphere" else _ellipsoid(n)
    start, lazy = np.mean([_log_f_final(fn, n, s, budget, "fast", "lazy") for s in seeds], axis=0)
    ref = np.mean([_log_f_final(fn, n, s, budget, "cmaes", "every")[1] for s in seeds])
    assert start - ref > 0.3  # the budget is enough to make progress ...
    assert abs(lazy - ref) < 0.3 * (start - ref)  # ... and lazy makes as much of it


@pytest.mark.slow
@pytest.mark.parametrize("function", ["sphere", "ellipsoid"])
def test_lazy_matches_every_at_n600(function: str) -> None:
    # n = 600 refreshes the decomposition every 5 generations. sigma0 = 0.1: at 0.5 the first
    # samples overshoot so far that 2000 evaluations only about recover the start.
    n, budget, seeds, s0 = 600, 2000, range(2), 0.1
    fn = _sphere if function == "sphere" else _ellipsoid(n)
    runs = [_log_f_final(fn, n, s, budget, "fast", "lazy", s0) for s in seeds]
    start, lazy = np.mean(runs, axis=0)
    every = np.mean([_log_f_final(fn, n, s, budget, "fast", "every", s0)[1] for s in seeds])
    assert start - every > 0.3
    assert abs(lazy - every) < 0.3 * (start - every)
