"""``lamarckctl run rm|tag|note|extend``: keep a run's record, remove a run, run one longer.

``run`` itself (``lamarckctl run --inheritance ...``) starts runs (:mod:`lamarckctl.cli.run`);
these subcommands act on runs that exist, named by id (``inspect runs`` lists them).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.options import BACKEND, CLUSTER, DRY_RUN, JSON, WORKERS

PREVIEW = typer.Option(False, "--dry-run", help="Show what would be removed; change nothing.")

if TYPE_CHECKING:
    from lamarckctl.store.api import Store

__all__ = ["register", "removal_lines", "held_gone", "confirm", "in_order"]

RUN_IDS = typer.Argument(
    ..., metavar="RUN", help="Run ids (`inspect runs` lists them).", callback=checks.store_id
)
YES = typer.Option(False, "--yes", "-y", help="Remove without asking.")


def _writable(ctx: typer.Context) -> Store:
    from lamarckctl.cli.options import db_path
    from lamarckctl.driver.setup import open_store

    store, _ = open_store(db_path(ctx))
    return store


def held_gone(store: Store, run_ids: list[int] | None = None, experiment_id: int | None = None):  # type: ignore[no-untyped-def]
    """The runs among those to remove whose driver is known dead on this host (their pid is
    gone): not held, whatever their heartbeat says."""
    from lamarckctl.driver.liveness import holder_is_gone

    runs = (
        store.list_runs(experiment_id)
        if experiment_id is not None
        else [store.get_run(i) for i in run_ids or []]
    )
    return {r.id for r in runs if holder_is_gone(r)}


def removal_lines(counts: dict[str, int]) -> str:
    """``run 1, individual 36, ...``: what a removal deletes, table by table."""
    return ", ".join(f"{table} {n}" for table, n in counts.items()) or "nothing"


def in_order(removed: dict[str, int], planned: dict[str, int]) -> dict[str, int]:
    """``removed`` in the order the preview listed the tables (parents first)."""
    order = {t: i for i, t in enumerate(planned)}
    return dict(sorted(removed.items(), key=lambda kv: order.get(kv[0], len(order))))


def confirm(what: str, yes: bool) -> None:
    """Ask before removing (unless ``--yes``); refuse where nobody can answer.

    Raises:
        ConfigError: no ``--yes`` and stdin is not a terminal.
        typer.Abort: the answer was no.
    """
    import sys

    from lamarckctl.errors import ConfigError

    if yes:
        return
    if not sys.stdin.isatty():
        raise ConfigError(f"removing {what} cannot be undone; give --yes to remove it")
    if not typer.confirm(f"remove {what}? This cannot be undone", default=False, err=True):
        raise typer.Abort()


def rm(
    ctx: typer.Context,
    run_ids: list[int] = RUN_IDS,
    dry_run: bool = PREVIEW,
    yes: bool = YES,
    as_json: bool = JSON,
) -> None:
    """Remove runs and everything they own (individuals, states, populations, tags) at once.

    One transaction: either every row of the runs goes, or none does. A run held by a live
    driver is refused; stop the driver first. --dry-run shows what would be removed.
    """
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.driver.liveness import STALE_AFTER_S

    ids = sorted(set(run_ids))
    with _writable(ctx) as store:
        counts = store.owned_rows(run_ids=ids)
        what = f"run{'s' if len(ids) > 1 else ''} {', '.join(map(str, ids))}"
        if dry_run:
            if as_json:
                print_json({"runs": ids, "would_remove": counts, "dry_run": True})
            else:
                out.print(f"would remove {what}: {removal_lines(counts)}", markup=False)
            return
        confirm(f"{what} ({removal_lines(counts)})", yes)
        removed = store.remove(
            ids, stale_after_s=STALE_AFTER_S, known_gone=held_gone(store, run_ids=ids)
        )
        store.reclaim_space()
    if as_json:
        print_json({"runs": ids, "removed": removed, "dry_run": False})
        return
    out.print(f"removed {what}: {removal_lines(in_order(removed, counts))}", markup=False)


def tag(
    ctx: typer.Context,
    run_id: int = typer.Argument(..., metavar="RUN", help="The run id.", callback=checks.store_id),
    tags: list[str] = typer.Argument(..., metavar="TAG", help="Tags to add (or remove)."),
    remove: bool = typer.Option(False, "--remove", help="Remove these tags instead."),
) -> None:
    """Tag a run (tags have no spaces or commas; `inspect runs` shows them)."""
    from lamarckctl.cli.console import out

    with _writable(ctx) as store:
        now = store.tag_run(run_id, remove=tags) if remove else store.tag_run(run_id, add=tags)
    out.print(f"run {run_id}: tags {', '.join(now) or 'none'}", markup=False)


def note(
    ctx: typer.Context,
    run_id: int = typer.Argument(..., metavar="RUN", help="The run id.", callback=checks.store_id),
    text: str | None = typer.Argument(None, metavar="TEXT", help="The note (replaces the old)."),
    clear: bool = typer.Option(False, "--clear", help="Remove the note."),
) -> None:
    """Keep a note with a run (shown by `inspect run` and `inspect runs --json`)."""
    from lamarckctl.cli.console import out

    value = _note_value(text, clear)
    with _writable(ctx) as store:
        store.set_run_note(run_id, value)
    out.print(f"run {run_id}: {'note cleared' if value is None else 'note kept'}", markup=False)


def _note_value(text: str | None, clear: bool) -> str | None:
    from lamarckctl.errors import ConfigError

    if clear and text is not None:
        raise ConfigError("give either a TEXT or --clear, not both")
    if not clear and text is None:
        raise ConfigError("give the note's TEXT (or --clear to remove the note)")
    return text


def extend(
    ctx: typer.Context,
    run_ids: list[int] = RUN_IDS,
    generations: int = typer.Option(
        ...,
        "--generations",
        "-g",
        help="The generations the runs are planned for from now on (more than now).",
        callback=checks.bounded(1, 100_000, "generations"),
    ),
    workers: int | None = WORKERS,
    backend: str | None = BACKEND,
    cluster: str | None = CLUSTER,
    allow_mixed_arithmetic: bool = typer.Option(
        False,
        "--allow-mixed-arithmetic",
        help="Go on with another floating-point arithmetic than the runs were computed with "
        "(as `resume --allow-mixed-arithmetic`); the store records the mix.",
    ),
    dry_run: bool = DRY_RUN,
    as_json: bool = JSON,
) -> None:
    """Run finished runs on to more generations, changing nothing they stored.

    The one exception to "a run keeps its experiment's config": the number of generations.
    Generation g of a run depends only on its seed and the generations before it, so an
    extended run's first generations are bit for bit those it had, and extending from G to
    G + k gives exactly the run made with G + k from the start (docs/running.md).
    """
    from lamarckctl.cli.console import err
    from lamarckctl.cli.run import _check_backend, _drive, _print_summary, _summary_rows
    from lamarckctl.driver.setup import runnable_config

    _check_backend(backend, workers, cluster)
    ids = list(dict.fromkeys(run_ids))
    with _writable(ctx) as store:
        runs = [store.get_run(i) for i in ids]
        from lamarckctl.errors import RunStateError
        from lamarckctl.store.runrecords import IMPORTED

        for r in runs:  # before --dry-run says it would, and before any run is changed
            if (r.message or "").startswith(IMPORTED):
                raise RunStateError(
                    f"run {r.id} was imported from an export and has no CMA states or "
                    "controllers to go on from; extend it in the store it was computed in"
                )
        configs: dict[int, Any] = {}
        for r in runs:
            if r.experiment_id not in configs:
                configs[r.experiment_id] = runnable_config(store.get_experiment(r.experiment_id))
        if dry_run:
            for r in runs:
                planned = r.planned_generations(configs[r.experiment_id].evolution.generations)
                err.print(
                    f"run {r.id}: would go on from generation "
                    f"{'-' if r.current_generation is None else r.current_generation} "
                    f"to {generations} (planned {planned})",
                    markup=False,
                )
            _print_summary(_summary_rows(store, runs), as_json)
            return
        for r in runs:  # every run checked before any is changed
            planned = r.planned_generations(configs[r.experiment_id].evolution.generations)
            if generations <= planned:
                from lamarckctl.errors import ConfigError

                raise ConfigError(
                    f"--generations: run {r.id} is planned for {planned} generations; give "
                    f"more than {planned} (a run is extended, never cut short)"
                )
        for r in runs:
            store.extend_run(r.id, generations, configs[r.experiment_id].evolution.generations)
        runs = [store.get_run(i) for i in ids]
        cfg = configs[runs[0].experiment_id]
        _drive(store, runs, cfg, workers, backend, as_json, cluster, allow_mixed_arithmetic)


def register(group: typer.Typer) -> None:
    """Add the subcommands to the ``run`` group."""
    group.command("rm")(rm)
    group.command("tag")(tag)
    group.command("note")(note)
    group.command("extend")(extend)
