"""``lamarckctl bench workers``: lifetimes per second on the process pool and on Dask.

Measured side by side in one run, on this machine: the same batch of short lifetimes (the
``spider`` body, CMA-ES population 20, a small budget, shortened episodes) on the process pool
and on a Dask ``LocalCluster``, each with 1 and then 2 worker processes. For every back end and
worker count:

- ``lifetimes_per_s``: the batch's lifetimes over its wall time, once the workers are started
  and warm (each has run one lifetime first: imports, MuJoCo's first compile);
- ``efficiency`` (at 2 workers): ``throughput(2) / (2 · throughput(1))``, 1.0 being perfect.

And for Dask: ``round_trip_s``, the mean time to submit a trivial task and get its result
back, and ``overhead_share`` = round trip / the mean lifetime of the batch: what Dask adds per
lifetime. A paper-scale lifetime is minutes long (``bench learn``), so its share there is far
smaller. ``identical`` checks that every back end computed the same fitnesses.

``--quick`` uses fewer and shorter lifetimes (about a minute in all).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import typer

__all__ = ["workers_bench", "WorkersBench", "BenchPlan", "bench_tasks", "time_batch"]


@dataclass(frozen=True)
class BenchPlan:
    """How many lifetimes, and how long each."""

    n_tasks: int
    budget: int
    settle_steps: int
    active_steps: int


FULL = BenchPlan(n_tasks=12, budget=40, settle_steps=500, active_steps=1500)
QUICK = BenchPlan(n_tasks=6, budget=40, settle_steps=250, active_steps=750)
POPSIZE = 20


@dataclass(frozen=True)
class WorkersBench:
    """The throughput of one back end with one worker count."""

    backend: str
    workers: int
    lifetimes: int
    wall_s: float
    lifetimes_per_s: float
    mean_lifetime_s: float


def bench_tasks(plan: BenchPlan, body_name: str = "spider") -> list:  # -> list[LifetimeTask]
    """The benchmark's lifetimes: the same body and budget, each with its own seed stream."""
    from lamarckctl.body.examples import example
    from lamarckctl.config import LearningSettings
    from lamarckctl.evolve.selection import Key
    from lamarckctl.sim.settings import EpisodeSettings
    from lamarckctl.workers.tasks import LifetimeTask

    body_json = example(body_name).to_json()
    learning = LearningSettings(budget=plan.budget, popsize=POPSIZE)
    episode = EpisodeSettings(settle_steps=plan.settle_steps, active_steps=plan.active_steps)
    return [
        LifetimeTask(0, Key(1, slot), body_json, None, learning, episode, root_seed=1)
        for slot in range(plan.n_tasks)
    ]


def time_batch(workers, tasks: list, clock: Callable[[], float] = time.perf_counter):
    """Run ``tasks`` on ``workers`` all at once; return (wall seconds, results in task order)."""
    t0 = clock()
    futures = [workers.submit(t) for t in tasks]
    pending = set(futures)
    while pending:
        for future in workers.completed(pending, timeout=5.0):
            pending.discard(future)
    wall = clock() - t0
    return wall, [f.result() for f in futures]


def _measure(name: str, workers, n: int, tasks: list, warm: list) -> tuple[WorkersBench, list]:
    time_batch(workers, warm)  # one lifetime per worker: imports and first compiles
    wall, results = time_batch(workers, tasks)
    mean = sum(r.wall_s for r in results) / len(results)
    return WorkersBench(name, n, len(tasks), wall, len(tasks) / wall, mean), results


def _fitnesses(results: list) -> list[float | None]:
    return [r.fitness for r in results]


@dataclass(frozen=True)
class _Row:
    backend: str
    one: WorkersBench
    two: WorkersBench

    @property
    def efficiency(self) -> float:
        return self.two.lifetimes_per_s / (2 * self.one.lifetimes_per_s)


def workers_bench(
    json_out: bool = typer.Option(False, "--json", help="Print the results as JSON."),
    quick: bool = typer.Option(False, "--quick", help="Fewer, shorter lifetimes (about a minute)."),
) -> None:
    """Lifetimes per second with 1 and 2 workers: process pool and Dask, side by side."""
    from lamarckctl.cli.console import err, out, print_json
    from lamarckctl.workers.process import ProcessWorkers

    plan = QUICK if quick else FULL
    tasks = bench_tasks(plan)
    warm = bench_tasks(BenchPlan(2, POPSIZE, plan.settle_steps, plan.active_steps))
    try:
        from lamarckctl.workers.dask_backend import DaskWorkers
    except ImportError:
        DaskWorkers = None  # noqa: N806
        err.print("Dask is not installed (pip install 'lamarckctl[dask]'): process pool only")

    rows: list[_Row] = []
    reference: list[float | None] | None = None
    identical = True
    round_trip = None
    for backend in ("process", "dask"):
        if backend == "dask" and DaskWorkers is None:
            continue
        measured = []
        for n in (1, 2):
            err.print(f"{backend}, {n} worker(s): {len(tasks)} lifetimes ...", markup=False)
            pool = ProcessWorkers(n) if backend == "process" else DaskWorkers(f"local:{n}")
            try:
                bench, results = _measure(backend, pool, n, tasks, warm[:n])
                if backend == "dask" and n == 1:
                    round_trip = pool.round_trip_s()
            finally:
                pool.close()
            measured.append(bench)
            fit = _fitnesses(results)
            reference = reference if reference is not None else fit
            identical = identical and fit == reference
        rows.append(_Row(backend, measured[0], measured[1]))

    lifetime = rows[0].one.mean_lifetime_s
    dask_info = None
    if round_trip is not None:
        dask_info = {
            "round_trip_s": round_trip,
            "overhead_share": round_trip / lifetime,
            "throughput_vs_process_1": rows[1].one.lifetimes_per_s / rows[0].one.lifetimes_per_s,
            "throughput_vs_process_2": rows[1].two.lifetimes_per_s / rows[0].two.lifetimes_per_s,
        }
    meta = {"quick": quick, "cpu_count": os.cpu_count(), "plan": asdict(plan), "popsize": POPSIZE}
    if json_out:
        print_json(
            {
                "meta": meta,
                "backends": {
                    r.backend: {"1": asdict(r.one), "2": asdict(r.two), "efficiency": r.efficiency}
                    for r in rows
                },
                "dask": dask_info,
                "identical": identical,
            }
        )
        return
    from rich.table import Table

    table = Table(title=f"bench workers ({'quick' if quick else 'full'}, {len(tasks)} lifetimes)")
    for col in ("back end", "lifetimes/s 1w", "lifetimes/s 2w", "efficiency", "lifetime s"):
        table.add_column(col, justify="left" if col == "back end" else "right")
    for r in rows:
        table.add_row(
            r.backend,
            f"{r.one.lifetimes_per_s:.3f}",
            f"{r.two.lifetimes_per_s:.3f}",
            f"{r.efficiency:.2f}",
            f"{r.one.mean_lifetime_s:.2f}",
        )
    out.print(table)
    if dask_info is not None:
        out.print(
            f"dask round trip {dask_info['round_trip_s'] * 1000:.1f} ms = "
            f"{dask_info['overhead_share']:.2%} of a {lifetime:.2f} s lifetime",
            markup=False,
        )
    out.print(f"identical results on every back end: {'yes' if identical else 'NO'}", markup=False)
