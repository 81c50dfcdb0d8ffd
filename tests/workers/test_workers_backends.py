"""Lifetimes as pure tasks, and the worker back ends that run them (one contract for all)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from faults import INJECTED, fail_lifetimes

from lamarckctl.config import config_from_mapping
from lamarckctl.evolve import Key, initial_plans
from lamarckctl.learn.state import default_state
from lamarckctl.workers import (
    InlineWorkers,
    LifetimeResult,
    LifetimeTask,
    ProcessWorkers,
    make_workers,
    run_lifetime,
)

CFG = config_from_mapping(
    {"learning": {"budget": 8, "popsize": 4}, "episode": {"settle_steps": 20, "active_steps": 100}},
    "test",
)
EPISODE = CFG.episode


@pytest.fixture(scope="module")
def tasks() -> list[LifetimeTask]:
    viable = [p for p in initial_plans(5, (4,), 6) if p.body.viable][:3]
    assert len(viable) == 3
    return [
        LifetimeTask(7, p.key, p.body.to_json(), None, CFG.learning, EPISODE, root_seed=5)
        for p in viable
    ]


def _same(a: LifetimeResult, b: LifetimeResult) -> bool:
    return (
        a.status == b.status
        and a.fitness == b.fitness
        and a.initial_fitness == b.initial_fitness
        and np.array_equal(a.best_params, b.best_params)
        and a.final_state.equals(b.final_state)
        and np.array_equal(a.curve_best, b.curve_best)
        and a.contacts == b.contacts
        and a.height_penalty == b.height_penalty
    )


def test_a_lifetime_is_a_function_of_its_task(tasks):
    one, two = run_lifetime(tasks[0]), run_lifetime(tasks[0])
    assert one.ok and _same(one, two)
    assert one.fitness >= one.initial_fitness  # the start mean counts towards the best
    assert one.curve_best.shape == (2,) and one.n_evals == 8
    assert one.start_state.rng_state is not None
    # Default start: mean 0, sigma0, C = I (SPEC §5).
    assert not one.start_state.mean.any() and one.start_state.sigma == CFG.learning.sigma0
    other = run_lifetime(tasks[1])
    assert other.fitness != one.fitness


def test_a_random_start_mean_comes_from_the_individuals_own_stream(tasks):
    learning = CFG.learning.model_copy(update={"start_mean": "random"})
    task = LifetimeTask(7, tasks[0].key, tasks[0].body_json, None, learning, EPISODE, 5)
    a, b = run_lifetime(task), run_lifetime(task)
    assert np.array_equal(a.start_state.mean, b.start_state.mean)
    assert a.start_state.mean.any() and np.abs(a.start_state.mean).max() <= 1.0


def test_a_given_start_state_is_used(tasks):
    res = run_lifetime(tasks[0])
    dim = res.final_state.dim
    start = default_state(dim, 0.1, mean=np.full(dim, 0.01))
    task = LifetimeTask(7, tasks[0].key, tasks[0].body_json, start, CFG.learning, EPISODE, 5)
    got = run_lifetime(task)
    assert np.array_equal(got.start_state.mean, start.mean) and got.start_state.sigma == 0.1


@pytest.mark.parametrize(
    ("body_json", "start_dim", "reason"),
    [
        ('{"type": "core", "children": [{"face": "UP"}]}', None, "GenotypeError"),
        (None, 3, "start state has dimension 3"),
    ],
)
def test_a_broken_lifetime_is_a_failed_result_not_an_exception(tasks, body_json, start_dim, reason):
    base = tasks[0]
    start = None if start_dim is None else default_state(start_dim)
    task = LifetimeTask(7, base.key, body_json or base.body_json, start, CFG.learning, EPISODE, 5)
    res = run_lifetime(task)
    assert res.status == "failed" and reason in res.reason and "\n" not in res.reason
    assert res.fitness is None and res.wall_s >= 0


def test_injected_faults_fail_the_named_individuals_only(tasks, monkeypatch):
    key = tasks[1].key
    fail_lifetimes(monkeypatch, (key.generation, key.slot))
    (bad, good), _ = _collect(InlineWorkers(), [tasks[1], tasks[0]])
    assert bad.status == "failed" and bad.reason == INJECTED
    assert good.ok


def test_results_check_their_own_invariants():
    with pytest.raises(ValueError):
        LifetimeResult(1, Key(0, 0), "ok", fitness=math.nan)
    with pytest.raises(ValueError):
        LifetimeResult(1, Key(0, 0), "failed")


def _collect(workers, tasks):
    events = []
    workers.on_progress = events.append
    with workers:
        futures = [workers.submit(t) for t in tasks]
        done = []
        while len(done) < len(futures):
            got = workers.completed([f for f in futures if f not in done], timeout=60)
            done.extend(got)
        return [f.result() for f in futures], events


@pytest.mark.parametrize("backend", ["inline", pytest.param("process", marks=pytest.mark.slow)])
def test_every_back_end_gives_the_same_results(tasks, backend):
    expected = [run_lifetime(t) for t in tasks]
    results, events = _collect(make_workers(backend, 2), tasks)
    assert all(_same(a, b) for a, b in zip(results, expected, strict=True))
    assert {(e.key, e.generation) for e in events} == {(t.key, g) for t in tasks for g in (1, 2)}


def test_inline_workers_run_in_submission_order_and_cancel_on_close(tasks):
    pool = InlineWorkers()
    first, second = pool.submit(tasks[0]), pool.submit(tasks[1])
    assert not first.done()
    assert pool.completed([second]) == [second]  # runs the queue up to the one asked for
    assert first.done() and second.done()
    third = pool.submit(tasks[2])
    pool.close(cancel=True)
    assert third.cancelled()


def test_an_unknown_back_end_is_refused():
    from lamarckctl.errors import ConfigError

    with pytest.raises(ConfigError, match="--backend"):
        make_workers("cluster")
    with pytest.raises(ConfigError, match="--workers"):
        make_workers("process", 0)


@pytest.mark.slow
def test_process_workers_hold_blas_to_one_thread():
    pool = ProcessWorkers(1)
    try:
        from concurrent.futures import wait

        fut = pool._pool.submit(_thread_info)
        wait([fut], timeout=120)
        info = fut.result()
    finally:
        pool.close()
    assert info["env"] == "1"
    assert all(n == 1 for n in info["blas"])


def _thread_info() -> dict:
    import os

    from threadpoolctl import threadpool_info

    return {
        "env": os.environ.get("OPENBLAS_NUM_THREADS"),
        "blas": [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"],
    }
