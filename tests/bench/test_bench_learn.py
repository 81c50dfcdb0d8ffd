"""The learning benchmark's bodies and its measurement plumbing (no timing assertions)."""

from __future__ import annotations

import math

import pytest

from lamarckctl.bench.learn import Plan, bench_body, twelve_hinge_body
from lamarckctl.body.examples import example
from lamarckctl.body.limits import apply_limits


def test_twelve_hinge_body_is_within_the_limits() -> None:
    body = twelve_hinge_body()
    assert body.n_hinges == 12 and body.n_modules == 17
    assert apply_limits(body) == body  # nothing collides or exceeds a limit


@pytest.mark.slow
def test_bench_body_reports_consistent_numbers() -> None:
    tiny = Plan(
        settle_steps=20,
        active_steps=200,
        raw_steps=500,
        engine_generations=1,
        cma_generations=1,
        naive_episodes=1,
        cmaes_asks=2,
        replay_steps=100,
        repeats=1,
    )
    r = bench_body("gecko", example("gecko"), tiny, n_threads=2)
    assert r.params == 1392 + 65 * 6
    for value in (r.raw_steps_per_s, r.engine_steps_per_s, r.lifetime_s, r.naive_lifetime_s):
        assert value > 0 and math.isfinite(value)
    assert r.floor_s == pytest.approx(15.0e6 / r.raw2_steps_per_s)
    assert r.ratio_to_floor == pytest.approx(r.lifetime_s / r.floor_s)
    assert r.speedup_vs_naive == pytest.approx(r.naive_lifetime_s / r.lifetime_s)
    assert 0 < r.cma_share < 1
