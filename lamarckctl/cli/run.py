"""``lamarckctl run`` and ``lamarckctl resume``: drive runs to the end, resumably.

``run`` names runs by condition and seed (creating the store, the experiment and the runs it
needs); ``resume`` picks up runs that stopped. Both share the workers across every run they
drive, show progress on stderr and print a summary of the runs on stdout. Ctrl-C (exit 130) and
SIGTERM (exit 143: a batch job's time limit, ``scancel``, ``timeout``) stop cleanly: what was
committed stays, the runs are ``interrupted``, and ``resume`` continues. A second signal stops at
once.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.options import (
    BACKEND,
    CLUSTER,
    CONFIG,
    DRY_RUN,
    EXPERIMENT,
    JSON,
    PHYSICS,
    WORKERS,
    preset_option,
)
from lamarckctl.wording import plural

if TYPE_CHECKING:
    from lamarckctl.cli.costs import Rate
    from lamarckctl.config import ExperimentConfig
    from lamarckctl.driver.setup import RunChoice
    from lamarckctl.store.api import Store
    from lamarckctl.store.records import RunRecord

__all__ = ["run", "resume"]


def _conditions(inheritance: str | None, novelty: bool | None, conditions: list[str] | None):
    from lamarckctl.conditions import (
        INHERITANCES,
        MODE_INHERITANCES,
        Condition,
        parse_conditions,
    )
    from lamarckctl.errors import ConfigError

    if conditions:
        if inheritance is not None or novelty is not None:
            raise ConfigError("use either --inheritance/--novelty or --conditions, not both")
        return parse_conditions(conditions, "--conditions")
    if inheritance is None:
        raise ConfigError(
            "say what to run: --inheritance darwin|lamarck [--novelty] (or a mode beyond the "
            f"paper: {'|'.join(MODE_INHERITANCES)}), or --conditions all"
        )
    if inheritance not in INHERITANCES:
        raise ConfigError(
            f"--inheritance: must be darwin or lamarck, or a mode beyond the paper "
            f"({', '.join(MODE_INHERITANCES)}), got {inheritance!r}"
        )
    return [Condition(inheritance, bool(novelty))]


def _check_backend(backend: str | None, workers: int | None, cluster: str | None = None) -> None:
    from lamarckctl.errors import ConfigError
    from lamarckctl.workers import BACKENDS

    if cluster is not None:
        from lamarckctl.workers.factory import check_cluster

        check_cluster(cluster, backend, workers)
        return

    if backend is not None and backend not in BACKENDS:
        raise ConfigError(f"--backend: must be one of {', '.join(BACKENDS)}, got {backend!r}")


def _summary_rows(store: Store, runs: list[RunRecord]) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    planned: dict[int, int] = {}
    for r in runs:
        r = store.get_run(r.id)
        if r.experiment_id not in planned:
            from lamarckctl.config import read_stored_config

            cfg = read_stored_config(store.get_experiment(r.experiment_id).config).config
            planned[r.experiment_id] = cfg.evolution.generations
        stats = store.generation_stats(r.id)
        last = stats[-1] if stats else None
        rows.append(
            {
                "run": r.id,
                "condition": r.condition.label,
                "seed": r.seed,
                "status": r.status.value,
                "generation": r.current_generation,
                "generations": r.planned_generations(planned[r.experiment_id]),
                "best_fitness": None if last is None else last.max_fitness,
                "mean_fitness": None if last is None else last.mean_fitness,
                "message": r.message,
            }
        )
    return rows


def _print_summary(rows: list[dict[str, Any]], as_json: bool) -> None:
    from lamarckctl.cli.console import print_json, print_table, table

    if as_json:
        print_json(rows)
        return
    t = table(
        ("run", "condition", "seed", "status", "generation", "max", "mean"),
        right=("run", "seed", "generation", "max", "mean"),
    )
    for r in rows:
        t.add_row(
            str(r["run"]),
            r["condition"],
            str(r["seed"]),
            r["status"],
            # As `inspect runs` shows it: the last committed generation of the planned ones.
            f"{'-' if r['generation'] is None else r['generation']}/{r['generations']}",
            "-" if r["best_fitness"] is None else f"{r['best_fitness']:.4g}",
            "-" if r["mean_fitness"] is None else f"{r['mean_fitness']:.4g}",
        )
    print_table(t)


def _drive(
    store: Store,
    runs: list[RunRecord],
    config: ExperimentConfig,
    workers: int | None,
    backend: str | None,
    as_json: bool,
    cluster: str | None = None,
    allow_mixed_arithmetic: bool = False,
) -> None:
    """Run ``runs`` on shared workers, show progress, print the summary, exit accordingly."""
    from lamarckctl.cli.console import err
    from lamarckctl.cli.runview import RunInfo, RunView
    from lamarckctl.driver import Driver
    from lamarckctl.driver.interrupts import Interrupts, Stopped
    from lamarckctl.driver.setup import runnable_config
    from lamarckctl.driver.watch import planned_config
    from lamarckctl.workers import make_workers

    configs: dict[int, ExperimentConfig] = {}
    infos = {}
    for r in runs:
        if r.experiment_id not in configs:
            configs[r.experiment_id] = runnable_config(store.get_experiment(r.experiment_id))
        ev = planned_config(configs[r.experiment_id], r).evolution
        label = f"run {r.id} {r.condition.label} seed {r.seed}"
        infos[r.id] = RunInfo(label, ev.mu, ev.lambda_, ev.generations)
    view = RunView(err, infos)
    chosen_backend = backend or config.workers.backend
    n = workers or config.workers.n_workers
    stopped: Stopped | None = None
    # Stop signals are handled from before the workers start until they are closed, so a
    # SIGTERM at any point stops cleanly and a second one at any point stops at once.
    with Interrupts() as signals, view:
        try:
            pool = make_workers(
                chosen_backend, n, on_progress=view.lifetime_progress, cluster=cluster
            )
            try:
                driver = Driver(
                    store,
                    pool,
                    view,
                    interrupts=signals,
                    allow_mixed_arithmetic=allow_mixed_arithmetic,
                )
                outcomes = driver.run([r.id for r in runs])
            finally:
                # Once the driver has returned, nothing in flight is wanted any more: do not
                # wait for running lifetimes (after a stop they may have minutes to go).
                pool.close(cancel=True)
        except KeyboardInterrupt as exc:
            stopped = exc if isinstance(exc, Stopped) else Stopped()
    rows = _summary_rows(store, runs)
    _print_summary(rows, as_json)
    if stopped is not None:
        left = [str(r["run"]) for r in rows if r["status"] == "interrupted"]
        err.print(
            f"interrupted by {stopped}: {plural(len(left), 'run')} {', '.join(left)} can "
            "continue with `lamarckctl resume`"
            if left
            else f"interrupted by {stopped}: no run is left to continue",
            markup=False,
        )
        raise typer.Exit(128 + stopped.signum)
    failed = [o for o in outcomes if o.status == "failed"]
    if failed:
        for o in failed:
            err.print(f"error: run {o.run_id} failed: {o.message}", markup=False)
        raise typer.Exit(1)


#: Continuing a run on another arithmetic (docs/reproducing.md, "The fingerprint and the store").
ALLOW_MIXED = typer.Option(
    False,
    "--allow-mixed-arithmetic",
    help="Continue runs computed with another floating-point arithmetic than this machine's "
    "(`lamarckctl fingerprint`), and accept workers of any; the store records the mix. "
    "Without it that is refused.",
)


def run(
    ctx: typer.Context,
    inheritance: str | None = typer.Option(
        None,
        "--inheritance",
        help="The inheritance of one condition: darwin, lamarck, or a mode beyond the paper "
        "(lamarck-mean, lamarck-best, lamarck-gated, lamarck-scaled; docs/inheritance.md).",
    ),
    novelty: bool | None = typer.Option(
        None,
        "--novelty/--no-novelty",
        help="Select on locomotion × novelty, or on locomotion alone (default).",
        show_default=False,
    ),
    conditions: list[str] | None = typer.Option(
        None,
        "--conditions",
        help="A condition such as lamarck,no-novelty, or a set: all (the paper's four), modes "
        "(the modes beyond the paper), every; SET,novelty keeps one objective (repeatable).",
        show_default=False,
    ),
    seed: int | None = typer.Option(
        None,
        "--seed",
        help="The runs' root seed; default: each condition's next unused one.",
        callback=checks.seed,
        show_default=False,
    ),
    seeds: str | None = typer.Option(
        None,
        "--seeds",
        metavar="SEEDS",
        help="Several seeds: 1-20, or 1,3,5-7 (at most 1000).",
        show_default=False,
    ),
    workers: int | None = WORKERS,
    backend: str | None = BACKEND,
    cluster: str | None = CLUSTER,
    preset: str | None = preset_option("paper for a new store, else the experiment's config"),
    config: Path | None = CONFIG,
    physics: str | None = PHYSICS,
    experiment: str | None = EXPERIMENT,
    allow_mixed_arithmetic: bool = ALLOW_MIXED,
    dry_run: bool = DRY_RUN,
    as_json: bool = JSON,
) -> None:
    """Run evolution for one or more conditions and seeds, sharing the workers across runs.

    Without a store, one is created with the chosen preset (default paper). Without a seed,
    each condition gets its next unused one. A run that stopped continues; a done run is
    reported and left alone. The subcommands act on runs that exist: remove them, tag
    them, keep a note, or run them on to more generations.
    """
    if ctx.invoked_subcommand is not None:
        return  # `run rm|tag|note|extend`: the subcommand does the work
    from lamarckctl.cli.console import err
    from lamarckctl.cli.options import db_path
    from lamarckctl.config import load_config, with_physics
    from lamarckctl.driver.setup import choose_runs, open_store, parse_seeds, pick_experiment
    from lamarckctl.errors import ConfigError

    # Every argument is checked before the store is touched: bad input changes nothing.
    conds = _conditions(inheritance, novelty, conditions)
    if seed is not None and seeds is not None:
        raise ConfigError("use either --seed or --seeds, not both")
    wanted_seeds = (
        [seed] if seed is not None else (parse_seeds(seeds) if seeds is not None else None)
    )
    _check_backend(backend, workers, cluster)
    given = preset is not None or config is not None
    want = load_config(config, preset or "paper") if given else None
    want = None if want is None else with_physics(want, physics)
    path = db_path(ctx)

    if not path.exists():
        cfg = with_physics(want or load_config(None, "paper"), physics)
        name = preset or (config.stem if config is not None else "paper")
        if dry_run:
            err.print(f"would create store {path} with the {name} config", markup=False)
            choices = [_new_choice(c, s) for c in conds for s in (wanted_seeds or [1])]
            _print_choices(choices, cfg, as_json, None, workers)
            return
        store, _ = open_store(path, create_with=cfg, name=name)
        err.print(
            f"no store at {path}: created it with the {name} config (experiment {name!r})",
            markup=False,
        )
    else:
        store, _ = open_store(path)
    with store:
        if physics is not None and want is None:
            # --physics alone: the experiment's own config on that engine (another experiment).
            from lamarckctl.config import read_stored_config

            own = pick_experiment(store, experiment).experiment.config
            want = with_physics(read_stored_config(own).config, physics)
        chosen = pick_experiment(store, experiment, want)
        if chosen.note:
            err.print(chosen.note, markup=False)
        exp = chosen.experiment
        from lamarckctl.driver.setup import runnable_config

        cfg = runnable_config(exp)
        choices = choose_runs(store, exp, conds, wanted_seeds)
        if dry_run:
            from lamarckctl.cli.costs import store_rate

            _print_choices(choices, cfg, as_json, store_rate(store, exp, cfg), workers)
            return
        for ch in choices:
            if ch.action == "done" and ch.run is not None:
                err.print(
                    f"run {ch.run.id} ({ch.condition.label}, seed {ch.seed}) is already done",
                    markup=False,
                )
        todo = [ch for ch in choices if ch.action != "done"]
        if not todo:
            _print_summary(_summary_rows(store, [c.run for c in choices if c.run]), as_json)
            return
        runs = [
            ch.run
            if ch.run is not None
            else store.create_run(exp.id, ch.condition.inheritance, ch.condition.novelty, ch.seed)
            for ch in todo
        ]
        _drive(store, runs, cfg, workers, backend, as_json, cluster, allow_mixed_arithmetic)


def _new_choice(condition: Any, seed: int) -> RunChoice:
    from lamarckctl.driver.setup import RunChoice

    return RunChoice(condition, seed, None, "new")


def _print_choices(
    choices: list[RunChoice],
    cfg: ExperimentConfig,
    as_json: bool,
    rate: Rate | None,
    workers: int | None,
) -> None:
    """The runs a ``run`` would start or continue, and their cost and time.

    The time is at ``rate``; without one (no lifetime in the store yet), at the physics rate
    measured now.
    """
    from lamarckctl.cli.console import print_json, print_table, table
    from lamarckctl.cli.costs import physics_rate, print_projected_cost, projected_cost

    rows: list[dict[str, Any]] = []
    for ch in choices:
        last = None if ch.run is None else ch.run.current_generation
        start = 0 if last is None else last + 1
        total = cfg.evolution.generations
        if ch.run is not None:
            total = ch.run.planned_generations(total)  # an extended run's own plan
        rows.append(
            {
                "condition": ch.condition.label,
                "seed": ch.seed,
                "run": None if ch.run is None else ch.run.id,
                "action": ch.action,
                "from_generation": None if ch.action in ("done", "busy") else start,
                "generations": total,
            }
        )
    todo = [ch.condition.inheritance for ch in choices if ch.action in ("new", "continue")]
    cost = projected_cost(cfg, todo, rate or physics_rate(cfg), workers)
    if as_json:
        print_json({"runs": rows, "projected": cost})
        return
    t = table(("condition", "seed", "run", "action", "from generation"), right=("seed", "run"))
    for r in rows:
        t.add_row(
            r["condition"],
            str(r["seed"]),
            "-" if r["run"] is None else str(r["run"]),  # a new run has no id yet
            r["action"],
            "-"
            if r["from_generation"] is None
            else f"{r['from_generation']} of 0..{r['generations']}",
        )
    print_table(t)
    print_projected_cost(cost)


def resume(
    ctx: typer.Context,
    run_ids: list[int] | None = typer.Option(
        None,
        "--run",
        help="A run to continue (repeatable).",
        show_default=False,
        callback=checks.store_id,
    ),
    every: bool = typer.Option(
        False, "--all", help="Every unfinished run: also never-started and failed ones."
    ),
    workers: int | None = WORKERS,
    backend: str | None = BACKEND,
    cluster: str | None = CLUSTER,
    allow_mixed_arithmetic: bool = ALLOW_MIXED,
    dry_run: bool = DRY_RUN,
    as_json: bool = JSON,
) -> None:
    """Continue stopped runs from their last complete generation.

    Without options: every interrupted run, and every run whose driver was killed. Offspring
    already stored for the generation in progress are kept, not recomputed.
    """
    from lamarckctl.cli.console import err
    from lamarckctl.cli.options import db_path
    from lamarckctl.driver.setup import open_store, resumable_runs, runnable_config
    from lamarckctl.errors import ConfigError
    from lamarckctl.store.records import RunStatus

    if run_ids and every:
        raise ConfigError("use either --run or --all, not both")
    _check_backend(backend, workers, cluster)
    store, _ = open_store(db_path(ctx))
    with store:
        runs = resumable_runs(store, run_ids or (), every_unfinished=every)
        for r in runs:
            if r.status is RunStatus.DONE:
                err.print(f"run {r.id} is already done", markup=False)
        runs = [r for r in runs if r.status is not RunStatus.DONE]
        if not runs:
            if not run_ids:
                err.print("nothing to resume", markup=False)
            if as_json:
                print_rows: list[dict[str, Any]] = []
                _print_summary(print_rows, True)
            return
        if dry_run:
            _print_summary(_summary_rows(store, runs), as_json)
            return
        configs = {r.experiment_id: runnable_config(store.get_experiment(r.experiment_id))
                   for r in runs}  # fmt: skip
        cfg = configs[runs[0].experiment_id]
        _drive(store, runs, cfg, workers, backend, as_json, cluster, allow_mixed_arithmetic)
