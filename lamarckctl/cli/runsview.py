"""The table of ``inspect runs``: one row per run, and ``--watch`` refreshing it in place.

Every value comes from the store (:mod:`lamarckctl.driver.watch` says where a run stands), so it
works from any terminal while a driver writes. :func:`watch` redraws the table every interval
with rich's ``Live`` on a terminal, or prints it again into a pipe, until Ctrl-C.
"""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lamarckctl.cli.console import FitTable
    from lamarckctl.config import ExperimentConfig
    from lamarckctl.store.api import Store
    from lamarckctl.store.glance import Glance
    from lamarckctl.store.records import ExperimentRecord, RunRecord

__all__ = ["WATCH_INTERVAL_S", "runs_rows", "runs_table", "dead_note", "watch", "age", "num"]

#: The shortest refresh interval of ``inspect runs --watch``, and the longest.
WATCH_INTERVAL_S = (0.2, 3600.0)


def num(value: float | None, digits: int = 4) -> str:
    """A number as the tables show it (``-`` for none)."""
    return "-" if value is None else f"{value:.{digits}g}"


def age(seconds: float | None) -> str:
    """A duration the way people say it: 8s, 4m, 2h 10m, 3d 4h."""
    if seconds is None:
        return "-"
    s = int(round(seconds))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m"
    if s < 86400:
        return f"{s // 3600}h {s % 3600 // 60}m"
    return f"{s // 86400}d {s % 86400 // 3600}h"


def runs_rows(
    store: Store | Glance, exp: ExperimentRecord, config: ExperimentConfig
) -> tuple[list[dict[str, Any]], list[RunRecord]]:
    """The rows of ``inspect runs`` for one experiment (its config as read, even one today's
    rules refuse: :func:`lamarckctl.cli.data.read_config`), and its runs whose driver is gone."""
    from lamarckctl.driver.watch import DEAD, planned_config, watch_run

    rows: list[dict[str, Any]] = []
    dead: list[RunRecord] = []
    for r in store.list_runs(exp.id):
        stats = store.generation_stats(r.id)
        last = stats[-1] if stats else None
        watch = watch_run(store, r, planned_config(config, r))
        if watch.status == DEAD:
            dead.append(r)
        rows.append(
            {
                "run": r.id,
                "experiment": exp.name,
                "experiment_id": exp.id,
                "condition": r.condition.label,
                "seed": r.seed,
                "status": watch.status,
                "generation": r.current_generation,
                "generations": r.planned_generations(config.evolution.generations),
                "extended": r.generations is not None,
                "in_progress": None
                if watch.generation is None
                else {"generation": watch.generation, "done": watch.done, "of": watch.size},
                "heartbeat_age_s": watch.heartbeat_age_s,
                "eta_s": watch.eta_s,
                "best_fitness": None if last is None else last.max_fitness,
                "mean_fitness": None if last is None else last.mean_fitness,
                "tags": list(r.tags),
                "note": r.note,
            }
        )
    return rows, dead


def runs_table(rows: list[dict[str, Any]], title: str | None = None) -> FitTable:
    from lamarckctl.cli.console import table
    from lamarckctl.driver.watch import DEAD

    running = {"running", DEAD}
    # Where no run is unfinished (or none running), the columns about progress say nothing.
    live = {
        "in progress": any(r["in_progress"] is not None for r in rows),
        "heartbeat": any(r["status"] in running for r in rows),
        "eta": any(r["eta_s"] is not None for r in rows),
    }
    cells = {
        "in progress": lambda r: (
            "-"
            if r["in_progress"] is None
            else f"g{r['in_progress']['generation']} "
            f"{r['in_progress']['done']}/{r['in_progress']['of']}"
        ),
        "heartbeat": lambda r: (
            f"{age(r['heartbeat_age_s'])} ago" if r["status"] in running else "-"
        ),
        "eta": lambda r: age(r["eta_s"]),
    }
    shown = [c for c in ("in progress", "heartbeat", "eta") if live[c]]
    tagged = ["tags"] if any(r["tags"] for r in rows) else []
    t = table(
        # "max", not "best": the population's statistics (non-viable members count with their
        # recorded 0); the best individual of a run is `inspect best`'s.
        [
            "run",
            "experiment",
            "condition",
            "seed",
            "status",
            "generation",
            *shown,
            "max",
            "mean",
            *tagged,
        ],  # fmt: skip
        right={"run", "seed", "generation", "in progress", "heartbeat", "eta", "max", "mean"},
        title=title,
    )
    for r in rows:
        t.add_row(
            str(r["run"]),
            r["experiment"],
            r["condition"],
            str(r["seed"]),
            r["status"],
            f"{'-' if r['generation'] is None else r['generation']}/{r['generations']}",
            *(cells[c](r) for c in shown),
            num(r["best_fitness"]),
            num(r["mean_fitness"]),
            *([", ".join(r["tags"]) or "-"] if tagged else []),
        )
    return t


def dead_note(r: RunRecord) -> str:
    return (
        f"run {r.id}: its driver ({r.driver_host} pid {r.driver_pid}) is gone; "
        "`lamarckctl resume` continues the run"
    )


def watch(
    store: Store | Glance, exp: ExperimentRecord, interval: float, config: ExperimentConfig
) -> None:
    """Refresh the runs table every ``interval`` seconds until Ctrl-C (which ends with 130)."""
    from datetime import datetime

    from rich.console import Console, Group
    from rich.live import Live
    from rich.text import Text

    from lamarckctl.cli.console import SHORTENED, out, render_table, table_width

    def frame() -> Group:
        rows, dead = runs_rows(store, exp, config)
        stamp = datetime.now().strftime("%H:%M:%S")
        title = f"experiment {exp.name!r} at {stamp}, every {interval:g} s (Ctrl-C stops)"
        rendered, shortened = render_table(runs_table(rows, title), table_width())
        notes = [dead_note(r) for r in dead] + ([SHORTENED] if shortened else [])
        return Group(rendered, *(Text(n, style="dim") for n in notes))

    if out.is_terminal:
        with Live(frame(), console=out, auto_refresh=False, transient=False) as live:
            while True:
                time.sleep(interval)
                live.update(frame(), refresh=True)
    console = Console(width=table_width() or 10**4, highlight=False)
    while True:  # into a pipe or file: one table after another
        console.print(frame())
        console.print()
        sys.stdout.flush()
        time.sleep(interval)
