"""Pilot study: how learned fitness and lifetime cost depend on episode length and budget.

For each body (the three example bodies and random viable bodies of the initial-population
kind) and each (active episode length, learning budget) point, one lifetime is learned exactly
as a run learns it (``workers.lifetime.run_lifetime``, Darwinian default start), and then the
final CMA-ES mean — what Lamarckian inheritance hands on — is evaluated on the learner's own
body. One CSV row per lifetime:

    body, n_hinges, active_steps, budget, popsize, initial, best, final_mean, wall_s

Usage (each lifetime's seed is fixed by the body and the grid point, so rows reproduce):

    .venv/bin/python studies/replication/pilot.py -o pilot.csv [--random 5] [--workers 2]
        [--active 1500,3000,5000] [--budgets 40,100,200] [--settle 250]
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

COLUMNS = [
    "body",
    "n_hinges",
    "active_steps",
    "budget",
    "popsize",
    "initial",
    "best",
    "final_mean",
    "wall_s",
]


def popsize_for(budget: int) -> int:
    """The CMA-ES population used at a budget: at least 5 generations, at most 20 per generation."""
    return max(4, min(20, budget // 5))


def bodies(n_random: int) -> list[tuple[str, str]]:
    from lamarckctl.body.examples import example
    from lamarckctl.body.operators import random_tree
    from lamarckctl.seeding import Purpose, rng_for

    out = [(name, example(name).to_json()) for name in ("gecko", "spider", "snake")]
    i = 0
    while len(out) < 3 + n_random:
        body = random_tree(4, rng_for(2026, 0, i, Purpose.INIT_BODY))
        i += 1
        if body.viable:
            out.append((f"random{i - 1}", body.to_json()))
    return out


def one(job: tuple[str, str, int, int, int]) -> dict[str, object]:
    from lamarckctl.body.tree import Body
    from lamarckctl.config import EpisodeSettings, LearningSettings
    from lamarckctl.evolve.selection import Key
    from lamarckctl.sim.episode import EpisodeRunner
    from lamarckctl.workers.lifetime import run_lifetime
    from lamarckctl.workers.tasks import LifetimeTask

    name, body_json, active, budget, settle = job
    popsize = popsize_for(budget)
    episode = EpisodeSettings(settle_steps=settle, active_steps=active)
    task = LifetimeTask(
        run_id=0,
        key=Key(0, 0),
        body_json=body_json,
        start_state=None,
        learning=LearningSettings(budget=budget, popsize=popsize),
        episode=episode,
        root_seed=7,  # one fixed learning stream: rows differ by body and grid point only
    )
    t0 = time.perf_counter()
    res = run_lifetime(task)
    wall = time.perf_counter() - t0
    final_mean = float("nan")
    if res.ok and res.final_state is not None:
        runner = EpisodeRunner(Body.from_json(body_json), episode, n_threads=1)
        final_mean = float(runner.evaluate(res.final_state.mean[None, :]).fitness[0])
    return {
        "body": name,
        "n_hinges": Body.from_json(body_json).n_hinges,
        "active_steps": active,
        "budget": budget,
        "popsize": popsize,
        "initial": res.initial_fitness,
        "best": res.fitness,
        "final_mean": final_mean,
        "wall_s": round(wall, 3),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--out", type=Path, required=True)
    ap.add_argument("--random", type=int, default=5, help="random viable bodies besides the 3")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--active", default="1500,3000,5000", help="active steps, comma-separated")
    ap.add_argument("--budgets", default="40,100,200", help="budgets, comma-separated")
    ap.add_argument("--settle", type=int, default=250)
    args = ap.parse_args()
    actives = [int(x) for x in args.active.split(",")]
    budgets = [int(x) for x in args.budgets.split(",")]
    jobs = [
        (name, body, a, b, args.settle)
        for name, body in bodies(args.random)
        for a in actives
        for b in budgets
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w", newline="") as fh, ProcessPoolExecutor(args.workers) as pool:
        writer = csv.DictWriter(fh, COLUMNS)
        writer.writeheader()
        for row in pool.map(one, jobs):
            writer.writerow(row)
            fh.flush()
            print(",".join(str(row[c]) for c in COLUMNS), file=sys.stderr)


if __name__ == "__main__":
    main()
