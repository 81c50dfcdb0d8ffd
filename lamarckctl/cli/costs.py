"""The "projected cost" block that ``init`` and ``run --dry-run`` print before anything runs.

``run --dry-run`` adds the time it will take, from a measured rate of physics steps per core
second (:class:`Rate`): the pace of the experiment's own lifetimes so far when it has some
(:func:`store_rate`: their wall time, CMA-ES included, over their physics steps), else the raw
physics rate of a 12-hinge body measured on this machine there and then (:func:`physics_rate`;
CMA-ES comes on top of it, about a tenth at paper scale, see docs/cluster.md).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lamarckctl.config import ExperimentConfig
    from lamarckctl.store.api import Store
    from lamarckctl.store.records import ExperimentRecord

__all__ = ["Rate", "store_rate", "physics_rate", "projected_cost", "print_projected_cost"]


@dataclass(frozen=True)
class Rate:
    """A measured pace: physics steps per core second, and where it was measured."""

    steps_per_core_s: float
    source: str


def store_rate(store: Store, exp: ExperimentRecord, cfg: ExperimentConfig) -> Rate | None:
    """The pace of the experiment's lifetimes so far (None before its first one)."""
    from lamarckctl.driver.projection import project

    learned = wall = 0.0
    for run in store.list_runs(exp.id):
        activity = store.run_activity(run.id, recent=0)
        if activity.mean_wall_s is not None and activity.learned:
            learned += activity.learned
            wall += activity.learned * activity.mean_wall_s
    if learned == 0 or wall <= 0:
        return None
    steps = learned * project(cfg).steps_per_lifetime
    return Rate(
        steps / wall,
        f"the pace of this experiment's {int(learned):,} lifetimes so far, "
        f"{wall / learned:.3g} s each with CMA-ES",
    )


def physics_rate(cfg: ExperimentConfig) -> Rate:
    """The raw physics rate of a 12-hinge body on one core of this machine, measured now."""
    from lamarckctl.bench.learn import twelve_hinge_body
    from lamarckctl.sim.bench import raw_step_rates
    from lamarckctl.sim.episode import EpisodeRunner

    runner = EpisodeRunner(twelve_hinge_body(), cfg.episode, n_threads=1)
    one, _ = raw_step_rates(runner, n_steps=2000, repeats=2)
    return Rate(
        one,
        "measured just now: the physics of a 12-hinge body on one core of this machine; "
        "CMA-ES adds to it",
    )


def _size(n: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n / 1e3:.3g} kB"


def projected_cost(
    cfg: ExperimentConfig,
    runs: Sequence[str] = (),
    rate: Rate | None = None,
    workers: int | None = None,
) -> dict[str, Any]:
    """The projection of one run of ``cfg`` and, for ``runs`` (their inheritances), the total.

    With a ``rate``, also the time: core-hours per run and for ``runs``, and the hours on
    ``workers`` cores (default the config's).
    """
    from lamarckctl.driver.projection import project

    proj = project(cfg)
    out: dict[str, Any] = {
        "upper_bound": True,
        "n_params": proj.n_params,
        "covariance": cfg.store.covariance,
        "codec": cfg.store.codec,
        "final_covariance_as": proj.final_codec,
        "per_run": {
            "lifetimes": proj.individuals,
            "physics_steps": proj.physics_steps,
            "store_bytes": {
                "darwin": round(proj.darwin_bytes),
                "lamarck": round(proj.lamarck_bytes),
            },
        },
    }
    if runs:
        out["these_runs"] = {
            "runs": len(runs),
            "lifetimes": proj.individuals * len(runs),
            "physics_steps": proj.physics_steps * len(runs),
            "store_bytes": round(sum(proj.run_bytes(r) for r in runs)),
        }
    if rate is not None:
        n = workers or cfg.workers.n_workers or os.cpu_count() or 1  # the config's None: all
        per_run = proj.physics_steps / rate.steps_per_core_s / 3600.0
        out["time"] = {
            "steps_per_core_s": rate.steps_per_core_s,
            "measured": rate.source,
            "core_hours_per_run": per_run,
            "core_hours": per_run * len(runs),
            "workers": n,
            # Runs share the workers; one lifetime runs on one of them at a time.
            "hours": per_run * len(runs) / n,
        }
    return out


def print_projected_cost(cost: dict[str, Any]) -> None:
    """Print :func:`projected_cost` as a few lines on stdout."""
    from lamarckctl.cli.console import out

    per = cost["per_run"]
    sizes = per["store_bytes"]
    lines = [
        f"projected cost (upper bounds: every body viable, with P = {cost['n_params']} "
        "controller parameters):",
        f"  per run: {per['lifetimes']:,} lifetimes, {per['physics_steps']:.3g} physics steps, "
        f"store {_size(sizes['darwin'])} (darwin) or {_size(sizes['lamarck'])} (lamarck) "
        f"with covariance = {cost['covariance']}, final C as {cost['final_covariance_as']}",
    ]
    if "these_runs" in cost:
        t = cost["these_runs"]
        lines.append(
            f"  these {t['runs']} runs: {t['lifetimes']:,} lifetimes, "
            f"{t['physics_steps']:.3g} physics steps, store {_size(t['store_bytes'])}"
        )
    if "time" in cost:
        t = cost["time"]
        these = (
            f"; these runs {_hours(t['core_hours'])} of core time, about {_hours(t['hours'])} "
            f"on {t['workers']} worker{'s' if t['workers'] != 1 else ''}"
            if "these_runs" in cost
            else ""
        )
        lines.append(
            f"  time: about {_hours(t['core_hours_per_run'])} of core time per run{these}, at "
            f"{t['steps_per_core_s']:,.0f} physics steps per core second ({t['measured']})"
        )
    for line in lines:
        out.print(line, markup=False)


def _hours(h: float) -> str:
    """Hours the way people say them: 40 s, 12 min, 3.2 h, 250 h."""
    s = h * 3600.0
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    return f"{h:.3g} h"
