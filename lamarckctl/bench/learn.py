"""The learning benchmark: how close one lifetime of learning runs to the physics floor.

For each benchmark body (``gecko``, ``spider`` and a 12-hinge body) it measures, side by side:

- ``raw_steps_per_s`` / ``raw2_steps_per_s``: raw ``mj_step`` throughput of the body's model from
  its settled state with ctrl = 0 (no controller), on 1 core (one ``MjData``) and on 2 cores (a
  ``mujoco.batch.Batch`` of 2 simulations on 2 threads), the best of a few repeats;
- ``engine_steps_per_s``: active-phase physics steps per second of
  :class:`~lamarckctl.sim.EpisodeRunner` while it evaluates whole CMA-ES generations (20
  candidates, all cores);
- ``engine_vs_mj_step``: like for like on one core, the engine's rate on the last measured
  generation's 20 candidates over the first ``replay_steps`` active steps
  (``engine1_steps_per_s``) over plain ``mj_step`` replaying the very same controls open-loop
  (``replay_steps_per_s``): 1.0 means no overhead at all. The raw rates above are
  measured at rest, where every box lies on the floor and each step solves more contacts than a
  walking robot's, so only this ratio isolates the engine's own cost;
- ``lifetime_s``: one projected lifetime (1000 episodes): model build and settle, the initial
  evaluation, 50 generations of evaluation at the measured rate, plus CMA-ES (``fast`` engine)
  time measured over whole generations at the body's P;
- ``floor_s`` = 15.0 M steps at the raw 2-core rate, and ``ratio_to_floor`` = lifetime / floor;
- ``cma_share``: the share of the lifetime spent in CMA-ES ask/tell;
- ``naive_lifetime_s``: the naive loop (controller hook and a contact-list scan in Python on
  every physics step, one candidate at a time, settle simulated every episode, stock
  ``cmaes.CMA``), projected from measured episodes and a measured ``cmaes`` generation;
  ``speedup_vs_naive`` = naive / ours.

:data:`QUICK` shortens the episodes and the slices (all projected by step and generation
counts), for a check that takes a minute rather than several; ``lamarckctl bench learn`` prints
the numbers. The raw MuJoCo rates come from :mod:`lamarckctl.sim.bench`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lamarckctl.config import EpisodeSettings, LearningSettings

if TYPE_CHECKING:
    from lamarckctl.body.tree import Body

__all__ = [
    "BUDGET",
    "FULL",
    "FULL_ACTIVE",
    "FULL_SETTLE",
    "QUICK",
    "BodyBench",
    "Plan",
    "bench_body",
    "twelve_hinge_body",
]

_SPEC_LEARNING, _SPEC_EPISODE = LearningSettings(), EpisodeSettings()
#: A lifetime (SPEC §5): 1000 evaluations in generations of 20, plus the initial evaluation.
BUDGET = _SPEC_LEARNING.budget
POPSIZE = _SPEC_LEARNING.popsize
GENERATIONS = BUDGET // POPSIZE
#: A paper-scale episode (SPEC §4): 2500 settle and 15000 active steps.
FULL_SETTLE, FULL_ACTIVE = _SPEC_EPISODE.settle_steps, _SPEC_EPISODE.active_steps
#: The physics floor of a lifetime: 1000 active phases of 15000 steps.
FLOOR_STEPS = BUDGET * FULL_ACTIVE


@dataclass(frozen=True)
class Plan:
    """How much to measure."""

    settle_steps: int
    active_steps: int
    raw_steps: int
    engine_generations: int
    cma_generations: int
    naive_episodes: int
    cmaes_asks: int
    replay_steps: int
    repeats: int


# 22 generations of the fast engine include one lazy eigendecomposition (every ~21 at P = 2172).
FULL = Plan(FULL_SETTLE, FULL_ACTIVE, 30000, 2, 22, 2, POPSIZE, 3000, 3)
QUICK = Plan(500, 3000, 10000, 1, 22, 1, 3, 1000, 2)


@dataclass(frozen=True)
class BodyBench:
    """The measured and projected numbers of one body (seconds, steps per second)."""

    body: str
    hinges: int
    params: int
    raw_steps_per_s: float
    raw2_steps_per_s: float
    engine_steps_per_s: float
    engine1_steps_per_s: float
    replay_steps_per_s: float
    engine_vs_mj_step: float
    lifetime_s: float
    floor_s: float
    ratio_to_floor: float
    cma_share: float
    cma_lifetime_s: float
    naive_lifetime_s: float
    speedup_vs_naive: float
    naive_episode_s: float
    cmaes_generation_s: float
    measured_generations: int
    measured_cma_generations: int
    measured_naive_episodes: int


def twelve_hinge_body() -> Body:
    """Four legs of three hinges each (rolled 90°, 0°, 90°) ending in a brick: 12 hinges."""
    from lamarckctl.body.modules import Face, ModuleType
    from lamarckctl.body.tree import Body, Node

    tip = Node(ModuleType.BRICK, 0)
    leg = Node(
        ModuleType.HINGE,
        90,
        (
            (
                Face.FRONT,
                Node(
                    ModuleType.HINGE,
                    0,
                    ((Face.FRONT, Node(ModuleType.HINGE, 90, ((Face.FRONT, tip),))),),
                ),
            ),
        ),
    )
    faces = (Face.FRONT, Face.BACK, Face.LEFT, Face.RIGHT)
    return Body(Node(ModuleType.CORE, 0, tuple((f, leg) for f in faces)))


def _cmaes_generation_s(n: int, asks: int, rng: np.random.Generator) -> float:
    """Seconds of one stock ``cmaes.CMA`` generation at dimension n (asks sampled, rest scaled)."""
    import cmaes

    opt = cmaes.CMA(mean=np.zeros(n), sigma=_SPEC_LEARNING.sigma0, population_size=POPSIZE, seed=1)
    times = []
    xs = []
    for _ in range(asks):
        t0 = time.perf_counter()
        xs.append(opt.ask())
        times.append(time.perf_counter() - t0)
    # The first ask of a generation decomposes C; the others cost the same as each other.
    ask_s = times[0] + (POPSIZE - 1) * float(np.mean(times[1:] if asks > 1 else times))
    sols = [(xs[i % asks], float(rng.normal())) for i in range(POPSIZE)]
    t0 = time.perf_counter()
    opt.tell(sols)
    return ask_s + (time.perf_counter() - t0)


def _fast_cma_s(n: int, generations: int, rng: np.random.Generator) -> float:
    """Seconds of ask + tell of the fast engine over ``generations`` generations at dimension n."""
    from lamarckctl.learn import default_state, make_engine

    engine = make_engine(
        "fast", default_state(n, _SPEC_LEARNING.sigma0), POPSIZE, np.random.default_rng(2)
    )
    spent = 0.0
    for _ in range(generations):
        t0 = time.perf_counter()
        x = engine.ask()
        engine.tell(x, rng.normal(size=POPSIZE))
        spent += time.perf_counter() - t0
    return spent


def bench_body(name: str, body: Body, plan: Plan, n_threads: int) -> BodyBench:
    """Measure one body (see the module docstring for every number)."""
    from lamarckctl.learn import default_state, make_engine
    from lamarckctl.sim import EpisodeRunner
    from lamarckctl.sim.bench import engine_and_replay_rates, raw_step_rates
    from lamarckctl.sim.reference import reference_episode

    rng = np.random.default_rng(0)
    settings = EpisodeSettings(settle_steps=plan.settle_steps, active_steps=plan.active_steps)
    active_scale = FULL_ACTIVE / plan.active_steps
    settle_scale = FULL_SETTLE / max(1, plan.settle_steps)

    t0 = time.perf_counter()
    runner = EpisodeRunner(body, settings, n_threads=n_threads)
    setup_s = (time.perf_counter() - t0) * settle_scale
    n = runner.n_params
    raw1, raw2 = raw_step_rates(runner, plan.raw_steps, plan.repeats)

    # Our lifetime: the initial evaluation, then whole CMA-ES generations.
    engine = make_engine(
        "fast", default_state(n, _SPEC_LEARNING.sigma0), POPSIZE, np.random.default_rng(1)
    )
    t0 = time.perf_counter()
    runner.evaluate(np.zeros((1, n)))
    init_s = (time.perf_counter() - t0) * active_scale
    eval_s = 0.0
    for _ in range(plan.engine_generations):
        x = engine.ask()
        t0 = time.perf_counter()
        f = runner.evaluate(x).fitness
        eval_s += time.perf_counter() - t0
        engine.tell(x, f)
    engine_rate = plan.engine_generations * POPSIZE * plan.active_steps / eval_s
    eval_gen_s = eval_s / plan.engine_generations * active_scale
    short = EpisodeSettings(
        settle_steps=plan.settle_steps, active_steps=min(plan.replay_steps, plan.active_steps)
    )
    engine1, replay = engine_and_replay_rates(body, short, x, plan.repeats)
    cma_s = _fast_cma_s(n, plan.cma_generations, rng) * GENERATIONS / plan.cma_generations
    lifetime = setup_s + init_s + GENERATIONS * eval_gen_s + cma_s
    floor = FLOOR_STEPS / raw2

    # The naive loop: one candidate at a time, Python every step, stock cmaes.
    params = rng.normal(0.0, 0.5, size=(plan.naive_episodes, n))
    t0 = time.perf_counter()
    for p in params:
        reference_episode(body, p, settings, contacts="scan", compiled=runner.compiled)
    naive_steps = plan.naive_episodes * (plan.settle_steps + plan.active_steps)
    naive_episode_s = (time.perf_counter() - t0) / naive_steps * (FULL_SETTLE + FULL_ACTIVE)
    cmaes_gen_s = _cmaes_generation_s(n, plan.cmaes_asks, rng)
    naive = (BUDGET + 1) * naive_episode_s + GENERATIONS * cmaes_gen_s

    return BodyBench(
        body=name,
        hinges=body.n_hinges,
        params=n,
        raw_steps_per_s=raw1,
        raw2_steps_per_s=raw2,
        engine_steps_per_s=engine_rate,
        engine1_steps_per_s=engine1,
        replay_steps_per_s=replay,
        engine_vs_mj_step=engine1 / replay,
        lifetime_s=lifetime,
        floor_s=floor,
        ratio_to_floor=lifetime / floor,
        cma_share=cma_s / lifetime,
        cma_lifetime_s=cma_s,
        naive_lifetime_s=naive,
        speedup_vs_naive=naive / lifetime,
        naive_episode_s=naive_episode_s,
        cmaes_generation_s=cmaes_gen_s,
        measured_generations=plan.engine_generations,
        measured_cma_generations=plan.cma_generations,
        measured_naive_episodes=plan.naive_episodes,
    )
