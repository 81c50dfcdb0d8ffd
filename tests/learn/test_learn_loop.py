"""The learning loop: budget, initial and best fitness, curves, failures, determinism."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from lamarckctl.errors import ConfigError
from lamarckctl.learn import CmaState, default_state, learn, n_generations, start_mean

TARGET = np.linspace(-0.5, 0.5, 8)


def _fitness(x: np.ndarray) -> np.ndarray:
    return -np.sum((x - TARGET) ** 2, axis=1)


class _Recorder:
    """An evaluate callable that records the batches it saw."""

    def __init__(self, fn=_fitness) -> None:
        self.fn = fn
        self.batches: list[np.ndarray] = []

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.batches.append(np.array(x))
        return self.fn(x)


def test_budget_initial_fitness_and_curves() -> None:
    ev = _Recorder()
    start = default_state(8)
    r = learn(ev, start, rng=np.random.default_rng(0), budget=200, popsize=20)
    # The start mean is evaluated once, alone, before the 10 generations of the budget.
    assert [b.shape for b in ev.batches] == [(1, 8)] + [(20, 8)] * 10
    assert np.array_equal(ev.batches[0][0], start.mean)
    assert r.initial_fitness == _fitness(start.mean[None])[0]
    assert r.n_evals == 200 and r.generations == 10 and r.n_failed == 0
    per_gen = [_fitness(b) for b in ev.batches[1:]]
    assert np.array_equal(r.curve_best, [f.max() for f in per_gen])
    assert np.allclose(r.curve_mean, [f.mean() for f in per_gen])
    # Fitness is the best of everything seen, the initial evaluation included.
    assert r.fitness == max(r.initial_fitness, r.curve_best.max())
    assert r.fitness > r.initial_fitness and r.improved
    assert _fitness(r.best_params[None])[0] == r.fitness
    assert r.final_state.generation == 10
    assert r.cma_time_s is None and r.eval_time_s is None


def test_initial_evaluation_counts_when_nothing_beats_it() -> None:
    # Start at the optimum: every sample is worse, so the start mean stays the best.
    start = default_state(8, mean=TARGET)
    r = learn(_fitness, start, rng=np.random.default_rng(1), budget=60, popsize=20)
    assert r.fitness == r.initial_fitness == 0.0
    assert r.best_generation == 0 and not r.improved
    assert np.array_equal(r.best_params, TARGET)
    assert r.curve_best.max() < r.fitness


def test_budget_not_a_multiple_runs_whole_generations() -> None:
    assert n_generations(1000, 20) == 50
    assert n_generations(1001, 20) == 51
    ev = _Recorder()
    r = learn(ev, default_state(8), rng=np.random.default_rng(0), budget=45, popsize=20)
    assert r.generations == 3 and r.n_evals == 60
    assert len(ev.batches) == 4


def test_zero_budget_only_evaluates_the_start() -> None:
    start = default_state(8)
    r = learn(_fitness, start, rng=np.random.default_rng(0), budget=0)
    assert r.generations == 0 and r.n_evals == 0
    assert r.fitness == r.initial_fitness
    assert r.final_state.equals(start)


def test_same_seed_same_lifetime_and_replay_from_start_state() -> None:
    a = learn(_fitness, default_state(8), rng=np.random.default_rng(5), budget=100)
    b = learn(_fitness, default_state(8), rng=np.random.default_rng(5), budget=100)
    assert np.array_equal(a.curve_best, b.curve_best)
    assert a.final_state.equals(b.final_state)
    assert np.array_equal(a.best_params, b.best_params)
    # The start state records the generator state, so it alone replays the lifetime.
    rng = np.random.default_rng()
    rng.bit_generator.state = a.start_state.rng_state
    c = learn(_fitness, a.start_state, rng=rng, budget=100)
    assert np.array_equal(c.curve_best, a.curve_best)
    assert c.final_state.rng_state == a.final_state.rng_state
    d = learn(_fitness, default_state(8), rng=np.random.default_rng(6), budget=100)
    assert not np.array_equal(d.curve_best, a.curve_best)


def test_both_engines_learn_the_same_lifetime_from_the_same_seed() -> None:
    start = CmaState(np.full(8, 0.2), 0.5, np.diag(np.linspace(0.5, 2, 8)), np.zeros(8),
                     np.zeros(8))  # fmt: skip
    a = learn(_fitness, start, rng=np.random.default_rng(3), budget=200, engine="fast",
              eig_mode="every")  # fmt: skip
    b = learn(_fitness, start, rng=np.random.default_rng(3), budget=200, engine="cmaes")
    assert np.allclose(a.curve_best, b.curve_best, atol=1e-10, rtol=0)
    assert a.final_state.equals(b.final_state, atol=1e-10)


def test_failed_evaluations_are_counted_and_left_out_of_the_curves() -> None:
    def flaky(x: np.ndarray) -> np.ndarray:
        f = _fitness(x)
        if x.shape[0] > 1:
            f[::4] = np.nan  # 5 of every 20
        return f

    r = learn(flaky, default_state(8), rng=np.random.default_rng(0), budget=100)
    assert r.n_failed == 25
    assert np.all(np.isfinite(r.curve_best)) and np.all(np.isfinite(r.curve_mean))
    assert np.isfinite(r.fitness)


def test_all_failed_generation_and_failed_initial_evaluation() -> None:
    calls = itertools.count()

    def broken_first(x: np.ndarray) -> np.ndarray:
        k = next(calls)
        return np.full(x.shape[0], np.nan) if k <= 1 else _fitness(x)

    r = learn(broken_first, default_state(8), rng=np.random.default_rng(0), budget=60)
    assert np.isnan(r.initial_fitness)
    assert np.isnan(r.curve_best[0]) and np.isnan(r.curve_mean[0])
    assert r.n_failed == 20
    assert np.isfinite(r.fitness) and r.best_generation >= 2


def test_progress_callback_and_injected_clock() -> None:
    seen: list[tuple[int, float, float]] = []
    ticks = itertools.count()
    r = learn(_fitness, default_state(8), rng=np.random.default_rng(0), budget=60,
              on_generation=lambda g, b, m: seen.append((g, b, m)),
              clock=lambda: float(next(ticks)))  # fmt: skip
    assert [g for g, _, _ in seen] == [1, 2, 3]
    assert [b for _, b, _ in seen] == r.curve_best.tolist()
    # Each clock call advances by 1: 1 tick for the initial evaluation, then per generation
    # 1 for ask and 1 for evaluate, and tell is timed from the end of evaluate.
    assert r.eval_time_s == 1 + 3 and r.cma_time_s == 3 * 2


def test_evaluate_must_not_change_the_candidates() -> None:
    def scribble(x: np.ndarray) -> np.ndarray:
        if x.shape[0] > 1:
            x[0, 0] = 99.0
        return _fitness(x)

    with pytest.raises(ValueError, match="read-only"):
        learn(scribble, default_state(8), rng=np.random.default_rng(0), budget=20)


def test_arguments_are_checked() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(ConfigError, match="budget"):
        learn(_fitness, default_state(8), rng=rng, budget=-1)
    with pytest.raises(ConfigError, match="popsize"):
        learn(_fitness, default_state(8), rng=rng, popsize=2)
    with pytest.raises(ConfigError, match="engine"):
        learn(_fitness, default_state(8), rng=rng, engine="nevergrad")
    with pytest.raises(ValueError, match="shape"):
        learn(lambda x: np.zeros(3), default_state(8), rng=rng, budget=20)


def test_random_start_mean() -> None:
    m = start_mean(2000, np.random.default_rng(0))
    assert m.shape == (2000,) and m.min() >= -1 and m.max() <= 1
    assert m.min() < -0.99 and m.max() > 0.99  # uniform over the whole interval
    assert np.array_equal(m, start_mean(2000, np.random.default_rng(0)))
