"""The physics benchmark: the warp engine and the C engine, side by side in one run.

``lamarckctl bench learn --physics warp`` measures, for one body (the gecko by default):

- ``batch``: world-steps per second of one body's batch of B candidates (B worlds on the warp
  device; B simulations on one C thread and on every core for the C engine), for each B of
  the plan, the best of ``repeats`` evaluations after a warm-up (the warm-up's time, minus a
  steady evaluation's, is ``compile_s``: Warp compiling or loading its kernels and the lane's
  buffers being allocated);
- ``in_flight``: world-steps per second summed over L lifetimes in flight at once, each
  evaluating its own CMA-ES generation (20 candidates) on its own runner, one thread per
  lifetime in one process (the warp engine's device shared; the C engine one core each);
- ``lifetime_s``: a paper-scale lifetime projected from the generation rate (1000 active phases
  of 15 000 steps plus the initial evaluation, at the rate of B = 20; settle and CMA-ES
  excluded: they are the same on both engines), for each engine.

Every number comes from this run: the two engines alternate on the same machine, so a burst of
load from other processes hits both. Nothing here is projected to a device that was not
measured.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from lamarckctl.config import EpisodeSettings

if TYPE_CHECKING:
    from lamarckctl.body.tree import Body

__all__ = ["PhysicsPlan", "PhysicsBench", "FULL_PHYSICS", "QUICK_PHYSICS", "bench_physics"]

#: A paper-scale lifetime: 1000 active phases (and the initial one) of 15 000 steps.
PAPER_EPISODES = 1001
PAPER_ACTIVE = EpisodeSettings().active_steps
GENERATION = 20


@dataclass(frozen=True)
class PhysicsPlan:
    """What to measure: batch sizes, lifetimes in flight, episode length, repeats."""

    batch_sizes: tuple[int, ...]
    in_flight: tuple[int, ...]
    settle_steps: int
    active_steps: int
    repeats: int


FULL_PHYSICS = PhysicsPlan((4, 20, 64, 256, 1024), (1, 2, 4), 100, 500, 2)
QUICK_PHYSICS = PhysicsPlan((4, 20, 64), (1, 2), 50, 200, 1)


@dataclass(frozen=True)
class PhysicsBench:
    """The measured rates (world-steps per second) and projections of both engines."""

    body: str
    hinges: int
    device: dict[str, str]
    batch: list[dict[str, Any]] = field(default_factory=list)
    in_flight: list[dict[str, Any]] = field(default_factory=list)
    lifetime_s: dict[str, float] = field(default_factory=dict)


def _rate(runner: Any, params: np.ndarray, steps: int, repeats: int) -> tuple[float, float]:
    """(first evaluation's seconds, best steady world-steps/s) of ``runner`` on ``params``."""
    t0 = time.perf_counter()
    runner.evaluate(params)
    first = time.perf_counter() - t0
    best = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        runner.evaluate(params)
        best = max(best, params.shape[0] * steps / (time.perf_counter() - t0))
    return first, best


def _in_flight(runners: list[Any], params: np.ndarray, steps: int) -> float:
    """World-steps/s summed over one generation on each runner, all in threads at once."""
    for r in runners:  # warm: compiled, lanes allocated
        r.evaluate(params)
    barrier = threading.Barrier(len(runners) + 1)

    def work(r: Any) -> None:
        barrier.wait()
        r.evaluate(params)

    threads = [threading.Thread(target=work, args=(r,)) for r in runners]
    for t in threads:
        t.start()
    barrier.wait()
    t0 = time.perf_counter()
    for t in threads:
        t.join()
    return len(runners) * params.shape[0] * steps / (time.perf_counter() - t0)


def bench_physics(name: str, body: Body, plan: PhysicsPlan, n_threads: int) -> PhysicsBench:
    """Measure both engines on ``body`` (see the module docstring for every number)."""
    from lamarckctl.sim import EpisodeRunner
    from lamarckctl.sim.warp_engine import WarpEpisodeRunner, device_info

    c_set = EpisodeSettings(settle_steps=plan.settle_steps, active_steps=plan.active_steps)
    w_set = c_set.model_copy(update={"physics": "warp"})
    steps = plan.active_steps
    rng = np.random.default_rng(0)
    c1 = EpisodeRunner(body, c_set, n_threads=1)
    call = EpisodeRunner(body, c_set, n_threads=n_threads)
    n = c1.n_params
    out = PhysicsBench(name, body.n_hinges, device_info())
    for b in plan.batch_sizes:
        params = rng.normal(0.0, 0.5, size=(b, n))
        warp = WarpEpisodeRunner(body, w_set, n_worlds=b)
        first, w_rate = _rate(warp, params, steps, plan.repeats)
        _, c_rate = _rate(c1, params, steps, plan.repeats)
        _, call_rate = _rate(call, params, steps, plan.repeats)
        out.batch.append(
            {
                "batch": b,
                "warp_steps_per_s": w_rate,
                "c1_steps_per_s": c_rate,
                "c_all_steps_per_s": call_rate,
                "warp_vs_c1": w_rate / c_rate,
                "compile_s": max(0.0, first - b * steps / w_rate),
            }
        )
    gen = rng.normal(0.0, 0.5, size=(GENERATION, n))
    for lifetimes in plan.in_flight:
        warps = [WarpEpisodeRunner(body, w_set, n_worlds=GENERATION) for _ in range(lifetimes)]
        cs = [EpisodeRunner(body, c_set, n_threads=1) for _ in range(lifetimes)]
        w_rate = _in_flight(warps, gen, steps)
        c_rate = _in_flight(cs, gen, steps)
        out.in_flight.append(
            {
                "lifetimes": lifetimes,
                "warp_steps_per_s": w_rate,
                "c_steps_per_s": c_rate,
                "warp_vs_c": w_rate / c_rate,
            }
        )
    at20 = next((r for r in out.batch if r["batch"] == GENERATION), out.batch[-1])
    work = PAPER_EPISODES * PAPER_ACTIVE
    out.lifetime_s.update(
        {
            "warp": work / at20["warp_steps_per_s"],
            "c_one_core": work / at20["c1_steps_per_s"],
            "c_all_cores": work / at20["c_all_steps_per_s"],
        }
    )
    return out
