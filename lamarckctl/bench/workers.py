"""The workers benchmark: lifetimes per second on the process pool and on Dask.

Measured side by side in one run, on this machine: the same batch of short lifetimes (the
``spider`` body, CMA-ES population 20, a small budget, shortened episodes) on four pools started
together: the process pool and a Dask ``LocalCluster``, each with 1 and with 2 worker processes.
Each pool first runs one lifetime per worker (imports, MuJoCo's first compile); then the batch
runs on every pool in turn, for a few rounds in alternating order so that a change in the
machine's load hits every pool alike. Per back end and worker count:

- ``lifetimes_per_s``: the batch's lifetimes over its median wall time;
- ``efficiency``: ``throughput(2 workers) / (2 · throughput(1 worker))``, 1.0 being perfect.

For Dask, its cost per lifetime two ways: ``round_trip_s``, the mean time to submit a trivial
task and get its result back, and ``extra_s_per_lifetime``, the measured difference in wall time
per lifetime to the process pool at 1 worker; each also as a share of the mean lifetime. A
paper-scale lifetime is minutes long (``bench learn``), so the shares there are far smaller.
``identical`` checks that every pool computed the same fitnesses.

:data:`QUICK` uses fewer and shorter lifetimes and two rounds (about a minute in all);
``lamarckctl bench workers`` prints the numbers.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

from lamarckctl.config import EpisodeSettings, LearningSettings
from lamarckctl.wording import count

__all__ = [
    "FULL",
    "QUICK",
    "BackendRow",
    "BenchPlan",
    "WorkersBench",
    "WorkersReport",
    "bench_tasks",
    "measure",
    "round_trip_s",
    "time_batch",
]


@dataclass(frozen=True)
class BenchPlan:
    """How many lifetimes, how long each, and how many rounds of the four pools."""

    n_tasks: int
    budget: int
    settle_steps: int
    active_steps: int
    rounds: int = 3


FULL = BenchPlan(n_tasks=8, budget=40, settle_steps=500, active_steps=1500, rounds=3)
QUICK = BenchPlan(n_tasks=4, budget=40, settle_steps=250, active_steps=750, rounds=2)
#: CMA-ES candidates per generation: the paper's (SPEC §5).
POPSIZE = LearningSettings().popsize


@dataclass(frozen=True)
class WorkersBench:
    """The throughput of one back end with one worker count (median over the rounds)."""

    backend: str
    workers: int
    lifetimes: int
    wall_s: float
    lifetimes_per_s: float
    round_walls_s: list[float]


def bench_tasks(plan: BenchPlan, body_name: str = "spider") -> list:  # -> list[LifetimeTask]
    """The benchmark's lifetimes: the same body and budget, each with its own seed stream."""
    from lamarckctl.body.examples import example
    from lamarckctl.evolve.selection import Key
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


def _pools(dask_workers):  # -> list of (backend, n, workers)
    """The pools to compare, started: process pool and Dask, with 1 and 2 workers each."""
    from lamarckctl.workers.process import ProcessWorkers

    pools = []
    for backend in ("process", "dask"):
        if backend == "dask" and dask_workers is None:
            continue
        for n in (1, 2):
            pool = ProcessWorkers(n) if backend == "process" else dask_workers(f"local:{n}")
            pools.append((backend, n, pool))
    return pools


@dataclass(frozen=True)
class BackendRow:
    backend: str
    one: WorkersBench
    two: WorkersBench

    @property
    def efficiency(self) -> float:
        return self.two.lifetimes_per_s / (2 * self.one.lifetimes_per_s)


def _median(values: list[float]) -> float:
    ordered = sorted(values)
    mid = len(ordered) // 2
    return ordered[mid] if len(ordered) % 2 else (ordered[mid - 1] + ordered[mid]) / 2


def round_trip_s(workers: Any, n: int = 50) -> float:
    """Mean seconds for Dask ``workers`` to run a trivial task and return it, one at a time."""
    client = workers.client
    client.submit(_noop, -1, pure=False).result()  # warm the connection
    t0 = time.perf_counter()
    for i in range(n):
        client.submit(_noop, i, pure=False).result()
    return (time.perf_counter() - t0) / n


def _noop(x: int) -> int:
    """A trivial task, for measuring Dask's round-trip overhead."""
    return x


@dataclass(frozen=True)
class WorkersReport:
    """Everything ``bench workers`` measured (see the module docstring)."""

    meta: dict[str, Any]
    rows: list[BackendRow]
    dask: dict[str, float] | None
    identical: bool
    n_tasks: int
    mean_lifetime_s: float


def measure(plan: BenchPlan, say: Callable[[str], None] = lambda _line: None) -> WorkersReport:
    """Run the benchmark of ``plan``; ``say`` hears what it is doing (one line at a time)."""
    tasks = bench_tasks(plan)
    warm = bench_tasks(BenchPlan(2, POPSIZE, plan.settle_steps, plan.active_steps))
    dask_workers: Any = None
    try:
        from lamarckctl.workers.dask_backend import DaskWorkers

        dask_workers = DaskWorkers
    except ImportError:
        say("Dask is not installed (pip install 'lamarckctl[dask]'): process pool only")

    say(f"starting the pools; then {plan.rounds} rounds of {len(tasks)} lifetimes each")
    pools = _pools(dask_workers)
    walls: dict[tuple[str, int], list[float]] = {(b, n): [] for b, n, _ in pools}
    lifetimes: list[float] = []
    identical = True
    reference: list[float | None] | None = None
    round_trip = None
    try:
        for _, n, pool in pools:
            time_batch(pool, warm[:n])  # one lifetime per worker: imports, first compiles
        for r in range(plan.rounds):
            # Alternate the order, so a drift in the machine's load hits every pool alike.
            for backend, n, pool in pools if r % 2 == 0 else pools[::-1]:
                say(f"round {r + 1}: {backend}, {count(n, 'worker')}")
                wall, results = time_batch(pool, tasks)
                walls[(backend, n)].append(wall)
                fit = [res.fitness for res in results]
                reference = reference if reference is not None else fit
                identical = identical and fit == reference
                if (backend, n) == ("process", 1):
                    lifetimes.extend(res.wall_s for res in results)
        for backend, n, pool in pools:
            if (backend, n) == ("dask", 1):
                round_trip = round_trip_s(pool)
    finally:
        for _, _, pool in pools:
            pool.close()

    lifetime = sum(lifetimes) / len(lifetimes)
    rows = []
    for backend in dict.fromkeys(b for b, _, _ in pools):
        one, two = (
            WorkersBench(
                backend,
                n,
                len(tasks),
                _median(walls[(backend, n)]),
                len(tasks) / _median(walls[(backend, n)]),
                walls[(backend, n)],
            )
            for n in (1, 2)
        )
        rows.append(BackendRow(backend, one, two))
    dask_info = None
    if round_trip is not None:
        process, dask_row = rows
        extra = (dask_row.one.wall_s - process.one.wall_s) / len(tasks)
        dask_info = {
            "round_trip_s": round_trip,
            "round_trip_share": round_trip / lifetime,
            "extra_s_per_lifetime": extra,
            "extra_share": extra / lifetime,
            "throughput_vs_process_1": dask_row.one.lifetimes_per_s / process.one.lifetimes_per_s,
            "throughput_vs_process_2": dask_row.two.lifetimes_per_s / process.two.lifetimes_per_s,
        }
    meta = {
        "cpu_count": os.cpu_count(),
        "load_average": list(os.getloadavg()),
        "plan": asdict(plan),
        "popsize": POPSIZE,
        "mean_lifetime_s": lifetime,
    }
    return WorkersReport(meta, rows, dask_info, identical, len(tasks), lifetime)
