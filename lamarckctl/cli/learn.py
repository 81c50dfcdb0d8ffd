"""``lamarckctl learn``: one lifetime of learning for one body, outside any experiment.

Builds the body's episode runner, evaluates the start mean (the initial fitness), runs CMA-ES for
the budget and reports the initial fitness, the fitness reached, the best fitness of every CMA-ES
generation and where the time went. Nothing is stored. A progress bar over the generations goes
to stderr; ``--json`` prints the result as JSON on stdout.

Random streams follow SPEC §11 with ``--seed`` as the root seed: CMA-ES sampling is stream
(seed, 0, 0, learning) and the optional random start mean stream (seed, 0, 0, start_mean), as for
individual 0 of generation 0 of a run.
"""

from __future__ import annotations

import time
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import typer

from lamarckctl.bounds import MAX_WORKERS
from lamarckctl.cli import checks
from lamarckctl.cli.options import JSON, PHYSICS
from lamarckctl.errors import ConfigError

if TYPE_CHECKING:
    from lamarckctl.body import Body
    from lamarckctl.learn.loop import LearningResult

__all__ = ["learn", "resolve_body"]

# The options' defaults are the config's (SPEC §4-5), written out so that building the CLI
# does not import the config models (pydantic: a tenth of a second at every start);
# tests/cli/test_cli_learn.py checks they are the config's.
_LEARNING = SimpleNamespace(budget=1000, popsize=20, engine="fast", eig="lazy", sigma0=0.5)
_EPISODE = SimpleNamespace(settle_steps=2500, active_steps=15000, joint_velocity_inputs=False)


def resolve_body(source: str) -> Body:
    """A body from a JSON file, ``-`` (stdin) or an example name (gecko, spider, snake).

    A path that exists wins over an example of the same name.
    """
    from lamarckctl.body.examples import EXAMPLE_NAMES, example
    from lamarckctl.cli.body import read_body

    if source != "-" and not Path(source).exists() and source in EXAMPLE_NAMES:
        return example(source)
    if source != "-" and not Path(source).exists():
        raise ConfigError(
            f"{source}: no such file or example body; give a body JSON file, - for stdin, "
            f"or one of {', '.join(EXAMPLE_NAMES)}"
        )
    return read_body(source)


def _fmt(x: float | None) -> str:
    """A fitness for the table: 4 decimals; None or NaN (failed) as ``nan``."""
    return "nan" if x is None or x != x else f"{x:.4f}"


def _report(body: Body, n_params: int, res: LearningResult, wall_s: float) -> dict[str, Any]:
    def num(x: float) -> float | None:
        return None if x != x else float(x)

    return {
        "body_hash": body.hash,
        "n_hinges": body.n_hinges,
        "n_params": n_params,
        "engine": res.engine,
        "eig_mode": res.eig_mode,
        "generations": res.generations,
        "n_evals": res.n_evals,
        "n_failed": res.n_failed,
        "initial_fitness": num(res.initial_fitness),
        "fitness": num(res.fitness),
        "best_generation": res.best_generation,
        "final_sigma": res.final_state.sigma,
        "curve_best": [num(v) for v in res.curve_best],
        "curve_mean": [num(v) for v in res.curve_mean],
        "cma_time_s": res.cma_time_s,
        "eval_time_s": res.eval_time_s,
        "wall_s": wall_s,
    }


def _print_table(rep: dict[str, Any]) -> None:
    from lamarckctl.cli.console import out, print_table, table
    from lamarckctl.cli.machine import arithmetic_line

    out.print(
        f"body {rep['body_hash'][:12]}: {rep['n_hinges']} hinges, {rep['n_params']} parameters; "
        f"engine {rep['engine']} ({rep['eig_mode']}), physics {rep['physics']}",
        markup=False,
    )
    out.print(f"initial fitness  {_fmt(rep['initial_fitness'])}", markup=False)
    out.print(
        f"fitness          {_fmt(rep['fitness'])}"
        f"  (generation {rep['best_generation']}; 0 = the start mean; exactly {rep['fitness']!r})",
        markup=False,
    )
    out.print(
        f"evaluations      {rep['n_evals']} in {rep['generations']} generations"
        f" + 1 initial, {rep['n_failed']} failed",
        markup=False,
    )
    out.print(
        f"time             {rep['wall_s']:.2f} s: episodes {rep['eval_time_s']:.2f} s, "
        f"CMA-ES {rep['cma_time_s']:.2f} s",
        markup=False,
    )
    out.print(f"arithmetic       {arithmetic_line(rep['arithmetic'])}", markup=False)
    t = table(("generation", "best", "mean"), right=("generation", "best", "mean"))
    for g, (b, m) in enumerate(zip(rep["curve_best"], rep["curve_mean"], strict=True), start=1):
        t.add_row(str(g), _fmt(b), _fmt(m))
    print_table(t)


def learn(
    body: str = typer.Argument(
        ..., help="A body JSON file, - for stdin, or an example name (gecko, spider, snake)."
    ),
    budget: int = typer.Option(
        _LEARNING.budget, "--budget", help=f"Episodes to spend learning (SPEC: {_LEARNING.budget})."
    ),
    popsize: int = typer.Option(
        _LEARNING.popsize, "--popsize", help=f"CMA-ES population size (SPEC: {_LEARNING.popsize})."
    ),
    seed: int = typer.Option(
        0, "--seed", help="Root seed of the random streams.", callback=checks.seed
    ),
    engine: str = typer.Option(_LEARNING.engine, "--engine", help="CMA-ES engine: fast or cmaes."),
    eig: str = typer.Option(
        _LEARNING.eig, "--eig", help="Eigendecomposition of the fast engine: lazy or every."
    ),
    sigma0: float = typer.Option(
        _LEARNING.sigma0, "--sigma0", help=f"Initial step size (SPEC: {_LEARNING.sigma0})."
    ),
    random_start: bool = typer.Option(
        False, "--random-start", help="Start from a random mean in [-1, 1] instead of 0."
    ),
    settle_steps: int = typer.Option(
        _EPISODE.settle_steps,
        "--settle-steps",
        help=f"Physics steps of the settle phase (SPEC: {_EPISODE.settle_steps}).",
    ),
    active_steps: int = typer.Option(
        _EPISODE.active_steps,
        "--active-steps",
        help=f"Physics steps of the active phase (SPEC: {_EPISODE.active_steps}).",
    ),
    joint_velocities: bool = typer.Option(
        _EPISODE.joint_velocity_inputs,
        "--joint-velocities",
        help="Feed hinge velocities to the controller too.",
    ),
    threads: int = typer.Option(
        1,
        "--threads",
        "-j",
        help="Threads simulating the candidates of a generation.",
        callback=checks.bounded(1, MAX_WORKERS, "threads"),
    ),
    physics: str | None = PHYSICS,
    as_json: bool = JSON,
) -> None:
    """Learn one body's controller with CMA-ES and report its fitness and learning curve."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    from lamarckctl.cli.console import err, print_json
    from lamarckctl.config import EpisodeSettings, LearningSettings, settings_from_options
    from lamarckctl.learn import n_generations
    from lamarckctl.sim.physics import require_physics

    engine_name = physics or "mujoco"
    require_physics(engine_name)  # before anything runs: the extra named, exit non-zero

    # The same rules as the config's [learning] and [episode] keys, named by option.
    learning = settings_from_options(
        LearningSettings,
        {
            "budget": budget,
            "popsize": popsize,
            "sigma0": sigma0,
            "engine": engine,
            "eig": eig,
            "start_mean": "random" if random_start else "zero",
        },
        {k: f"--{k}" for k in ("budget", "popsize", "sigma0", "engine", "eig")},
    )
    settings = settings_from_options(
        EpisodeSettings,
        {
            "settle_steps": settle_steps,
            "active_steps": active_steps,
            "joint_velocity_inputs": joint_velocities,
            "physics": engine_name,
        },
        {
            "settle_steps": "--settle-steps",
            "active_steps": "--active-steps",
            "joint_velocity_inputs": "--joint-velocities",
            "physics": "--physics",
        },
    )

    the_body = resolve_body(body)
    if not the_body.viable:
        raise ConfigError(
            f"the body has {the_body.n_hinges} hinge(s); it needs at least 4 to learn "
            "(non-viable bodies get fitness 0 and do not learn)"
        )

    from lamarckctl.workers.lifetime import learn_body

    wall0 = time.perf_counter()
    total = n_generations(budget, popsize)

    with Progress(
        TextColumn("learning"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("best {task.fields[best]}"),
        console=err,
        transient=True,
    ) as bar:
        task = bar.add_task("learn", total=total, best="-")

        def on_generation(gen: int, best: float, _mean: float) -> None:
            bar.update(task, completed=gen, best=_fmt(best))

        learned = learn_body(
            the_body,
            learning,
            settings,
            seed,
            n_threads=threads,
            on_generation=on_generation,
            clock=time.perf_counter,
        )
    rep = _report(the_body, learned.n_params, learned.result, time.perf_counter() - wall0)
    from lamarckctl.cli.machine import arithmetic_report

    rep["physics"] = engine_name
    rep["arithmetic"] = arithmetic_report(engine_name)
    if as_json:
        print_json(rep)
    else:
        _print_table(rep)
