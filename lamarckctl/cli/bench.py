"""``lamarckctl bench learn``: how close one lifetime of learning runs to the physics floor.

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

``--quick`` shortens the episodes and the slices (all projected by step and generation counts),
for a check that takes a minute rather than several.
"""

from __future__ import annotations

import os
import time
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import typer

from lamarckctl.bounds import MAX_WORKERS
from lamarckctl.cli import checks
from lamarckctl.cli.command import LamarckTyper

if TYPE_CHECKING:
    from lamarckctl.body.tree import Body
    from lamarckctl.sim import EpisodeRunner, EpisodeSettings

__all__ = ["app", "BodyBench", "bench_body", "twelve_hinge_body"]

app = LamarckTyper(
    help="Speed benchmarks: measured side by side, in one run.",
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"]},
)

#: A lifetime (SPEC §5): 1000 evaluations in generations of 20, plus the initial evaluation.
BUDGET = 1000
POPSIZE = 20
GENERATIONS = BUDGET // POPSIZE
FULL_SETTLE, FULL_ACTIVE = 2500, 15000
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


def _raw_rates(runner: EpisodeRunner, n_steps: int, repeats: int) -> tuple[float, float]:
    """Raw mj_step steps/s from the settled state with ctrl = 0: 1 core, 2 cores (best of N)."""
    import mujoco
    from mujoco.batch import Batch

    from lamarckctl.sim.episode import STATE_SPEC

    m = runner.compiled.model
    d = mujoco.MjData(m)
    batch = Batch(m, 2, nthread=2)
    one = two = 0.0
    for _ in range(repeats):
        mujoco.mj_setState(m, d, runner.settled_state, STATE_SPEC)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, n_steps)
        one = max(one, n_steps / (time.perf_counter() - t0))
        batch.state[:] = runner.settled_state
        t0 = time.perf_counter()
        batch.step(nstep=n_steps)
        two = max(two, 2 * n_steps / (time.perf_counter() - t0))
    return one, two


def _cmaes_generation_s(n: int, asks: int, rng: np.random.Generator) -> float:
    """Seconds of one stock ``cmaes.CMA`` generation at dimension n (asks sampled, rest scaled)."""
    import cmaes

    opt = cmaes.CMA(mean=np.zeros(n), sigma=0.5, population_size=POPSIZE, seed=1)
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

    engine = make_engine("fast", default_state(n, 0.5), POPSIZE, np.random.default_rng(2))
    spent = 0.0
    for _ in range(generations):
        t0 = time.perf_counter()
        x = engine.ask()
        engine.tell(x, rng.normal(size=POPSIZE))
        spent += time.perf_counter() - t0
    return spent


def _like_for_like(
    body: Body, settings: EpisodeSettings, params: np.ndarray, repeats: int
) -> tuple[float, float]:
    """Steps/s on one core: the engine on ``params``, and mj_step replaying its controls.

    The two alternate ``repeats`` times and the best rate of each counts, so that a burst of
    load from other processes on the machine hits neither more than the other.
    """
    import mujoco

    from lamarckctl.sim import EpisodeRunner
    from lamarckctl.sim.episode import STATE_SPEC

    runner = EpisodeRunner(body, settings, n_threads=1)
    cb = runner.compiled
    d = mujoco.MjData(cb.model)
    steps = params.shape[0] * settings.active_steps
    blocks = [
        min(settings.control_every, settings.active_steps - b * settings.control_every)
        for b in range(settings.n_updates)
    ]
    engine = replay = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        controls = runner.evaluate(params, record_controls=True).controls
        engine = max(engine, steps / (time.perf_counter() - t0))
        assert controls is not None
        t0 = time.perf_counter()
        for u in controls:
            mujoco.mj_setState(cb.model, d, runner.settled_state, STATE_SPEC)
            for b, nstep in enumerate(blocks):
                d.ctrl[cb.actuator_ids] = u[b]
                mujoco.mj_step(cb.model, d, nstep)
        replay = max(replay, steps / (time.perf_counter() - t0))
    return engine, replay


def bench_body(name: str, body: Body, plan: Plan, n_threads: int) -> BodyBench:
    """Measure one body (see the module docstring for every number)."""
    from lamarckctl.learn import default_state, make_engine
    from lamarckctl.sim import EpisodeRunner, EpisodeSettings
    from lamarckctl.sim.reference import reference_episode

    rng = np.random.default_rng(0)
    settings = EpisodeSettings(settle_steps=plan.settle_steps, active_steps=plan.active_steps)
    active_scale = FULL_ACTIVE / plan.active_steps
    settle_scale = FULL_SETTLE / max(1, plan.settle_steps)

    t0 = time.perf_counter()
    runner = EpisodeRunner(body, settings, n_threads=n_threads)
    setup_s = (time.perf_counter() - t0) * settle_scale
    n = runner.n_params
    raw1, raw2 = _raw_rates(runner, plan.raw_steps, plan.repeats)

    # Our lifetime: the initial evaluation, then whole CMA-ES generations.
    engine = make_engine("fast", default_state(n, 0.5), POPSIZE, np.random.default_rng(1))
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
    short = replace(settings, active_steps=min(plan.replay_steps, settings.active_steps))
    engine1, replay = _like_for_like(body, short, x, plan.repeats)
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


@app.command("learn")
def learn_bench(
    json_out: bool = typer.Option(False, "--json", help="Print the results as JSON."),
    quick: bool = typer.Option(
        False, "--quick", help="Short episodes and slices, projected (about a minute)."
    ),
    threads: int = typer.Option(
        0,
        "--threads",
        help="Threads for the engine; 0 uses every core.",
        callback=checks.bounded(0, MAX_WORKERS, "threads"),
    ),
) -> None:
    """Measure one lifetime of learning against the physics floor and a naive loop."""
    from lamarckctl.body.examples import example
    from lamarckctl.cli.console import err, print_json

    n_threads = threads or (os.cpu_count() or 1)
    plan = QUICK if quick else FULL
    bodies = [("gecko", example("gecko")), ("spider", example("spider"))]
    bodies.append(("twelve", twelve_hinge_body()))
    results = []
    for name, body in bodies:
        err.print(f"benchmarking {name} ({body.n_hinges} hinges) ...", markup=False)
        results.append(bench_body(name, body, plan, n_threads))
    meta = {
        "quick": quick,
        "threads": n_threads,
        "cpu_count": os.cpu_count(),
        "episode_steps": [plan.settle_steps, plan.active_steps],
        "projected_to": [FULL_SETTLE, FULL_ACTIVE],
    }
    if json_out:
        print_json({"meta": meta, "bodies": {r.body: asdict(r) for r in results}})
        return
    from lamarckctl.cli.console import print_table, table

    cols = [
        ("body", "body", "{}"),
        ("h", "hinges", "{}"),
        ("raw/s 1c", "raw_steps_per_s", "{:,.0f}"),
        ("raw/s 2c", "raw2_steps_per_s", "{:,.0f}"),
        ("engine/s", "engine_steps_per_s", "{:,.0f}"),
        ("vs mj_step", "engine_vs_mj_step", "{:.2f}"),
        ("lifetime s", "lifetime_s", "{:.1f}"),
        ("floor s", "floor_s", "{:.1f}"),
        ("ratio", "ratio_to_floor", "{:.2f}"),
        ("cma share", "cma_share", "{:.3f}"),
        ("naive s", "naive_lifetime_s", "{:.0f}"),
        ("speed-up", "speedup_vs_naive", "{:.1f}"),
    ]
    headers = [title for title, _, _ in cols]
    t = table(
        headers,
        right=headers[1:],
        title=f"bench learn ({'quick' if quick else 'full'}, {n_threads} threads)",
    )
    for r in results:
        row = asdict(r)
        t.add_row(*[fmt.format(row[key]) for _, key, fmt in cols])
    print_table(t)


# `bench workers` lives in its own module (the worker back ends' benchmark).
from lamarckctl.cli.bench_workers import workers_bench  # noqa: E402

app.command("workers")(workers_bench)
# `bench store` too: bytes and seconds per stored covariance.
from lamarckctl.cli.bench_store import store_bench  # noqa: E402

app.command("store")(store_bench)
