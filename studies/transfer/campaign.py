"""The transfer study's campaign: one donor's rows, written per donor, resumable, on a pool.

A donor is the unit of work. :func:`donor_rows` learns donor ``d`` (and, for a long donor, its
longer lifetime), evaluates every child's five starts with one episode each and learns each
child from three (four more lifetimes for a long donor's children: the long donor's two
starts), and returns one row per child. The rows are a function of the :class:`Design` and
``d`` alone (and the machine's arithmetic: the fingerprint key is in every row), so the
campaign can run its donors on any number of worker processes, in any order, and a rerun
only computes the donors whose file is missing.

Files under the campaign's folder OUT:

- ``design.json``: the design; a rerun with another design (other than its ``n_donors``) is
  refused, so a campaign's rows always belong together.
- ``machine.json``: ``lamarckctl fingerprint --json`` of the machine that started it; a rerun
  on another arithmetic is refused (its rows would not be the same rows).
- ``donors/dNNN.csv``: donor NNN's rows (:data:`COLUMNS`), written atomically when the donor
  ends — commit them as they come.
- ``costs/dNNN.json``: what donor NNN cost (CPU seconds per lifetime group, wall time, the
  machine's load): not part of the rows, since timings differ between reruns.

    python -m studies.transfer.campaign OUT [--donors 40] [--workers 2]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import multiprocessing as mp
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from lamarckctl.body.tree import Body
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.config import EpisodeSettings, LearningSettings, config_from_mapping
from lamarckctl.learn.state import CmaState
from lamarckctl.workers.lifetime import default_start_state, learn_body
from studies.transfer.design import (
    Child,
    Design,
    child_key,
    choose_children,
    donor_body,
    donor_key,
    mapped_share,
    mapped_starts,
    random_start,
)

__all__ = [
    "COLUMNS",
    "Donor",
    "settings",
    "learn_donor",
    "child_row",
    "donor_rows",
    "run",
    "donor_file",
    "read_rows",
    "main",
]

#: The columns of a donor file, in order. ``*_long`` are empty for a donor without the longer
#: lifetime. Fitness is SPEC §4's; "initial" is one episode of a start, "learned" a lifetime's
#: locomotion fitness (the best episode, the first candidate included). ``failed`` is empty, or
#: why the child could not be simulated (its numbers are then empty: a failure is data).
COLUMNS = [
    "donor",
    "child",
    "long",
    "donor_modules",
    "donor_hinges",
    "donor_initial",
    "donor_fitness",
    "donor_fitness_long",
    "operator",
    "steps",
    "chain",
    "stratum",
    "distance",
    "tree_distance",
    "child_modules",
    "child_hinges",
    "mapped_share",
    "initial_zero",
    "initial_random",
    "initial_mean",
    "initial_best",
    "initial_mean_long",
    "initial_best_long",
    "learned_darwin",
    "learned_lamarck",
    "learned_code",
    "learned_lamarck_long",
    "learned_code_long",
    "code_first",
    "code_best_generation",
    "code_first_long",
    "code_best_generation_long",
    "lamarck_best_generation",
    "darwin_best_generation",
    "body",
    "fingerprint",
    "failed",
]


def settings(design: Design) -> tuple[LearningSettings, EpisodeSettings]:
    """The learning and episode settings of the design's preset (donors' and children's)."""
    config = config_from_mapping({}, preset=design.preset)
    return config.learning, config.episode


@dataclass(frozen=True)
class Lifetime:
    """What a row needs of one donor lifetime: its final state, best parameters, fitness."""

    final: CmaState
    best: np.ndarray
    fitness: float
    initial: float


@dataclass(frozen=True)
class Donor:
    """A learned donor: its body, its lifetime and, for a long donor, the longer one."""

    index: int
    body: Body
    short: Lifetime
    long: Lifetime | None
    cpu_s: float
    long_cpu_s: float


def _lifetime(
    body: Body, learning: LearningSettings, episode: EpisodeSettings, seed: int, key: Any
) -> Lifetime:
    res = learn_body(body, learning, episode, seed, key).result
    return Lifetime(res.final_state, res.best_params, res.fitness, res.initial_fitness)


def learn_donor(design: Design, d: int) -> Donor:
    """Donor ``d``: its body, learned at the preset's budget and, if long, at ``long_budget``.

    Both lifetimes learn from the default start on the donor's stream, so the long one is the
    short one continued (the first generations are the same).
    """
    learning, episode = settings(design)
    body = donor_body(design, d)
    t0 = time.process_time()
    short = _lifetime(body, learning, episode, design.root_seed, donor_key(d))
    t1 = time.process_time()
    long = None
    if design.is_long(d):
        longer = learning.model_copy(update={"budget": design.long_budget})
        long = _lifetime(body, longer, episode, design.root_seed, donor_key(d))
    return Donor(d, body, short, long, t1 - t0, time.process_time() - t1)


def _fmt(x: float | int | None) -> str:
    if x is None:
        return ""
    if isinstance(x, float):
        return "nan" if math.isnan(x) else repr(x)
    return str(x)


def child_row(design: Design, donor: Donor, child: Child, fingerprint: str) -> dict[str, str]:
    """Child ``child`` of ``donor``: its five starts evaluated, its three (five) lifetimes.

    The lifetimes share the child's learning stream (common random numbers: the three starts
    see the same CMA-ES draws), so a Lamarckian-minus-Darwinian difference is the start's alone.
    The code's pair is the authors' first-candidate rule (SPEC §12.1): the mapped best
    parameters are candidate 0 of the first generation (counted in the budget, told to CMA-ES)
    and the mapped final distribution is the CMA-ES start.
    """
    from lamarckctl.sim.episode import EpisodeRunner

    learning, episode = settings(design)
    d, j = donor.index, child.index
    key = child_key(d, j)
    body = child.body
    dim = BrainLayout(body.n_hinges).n_params
    darwin = default_start_state(learning, design.root_seed, key, dim)
    zero = np.zeros(dim)
    rand = random_start(design, d, j, dim)

    def starts(lt: Lifetime) -> tuple[CmaState, np.ndarray]:
        return mapped_starts(body, donor.body, lt.final, lt.best, learning.sigma0)

    lam, best = starts(donor.short)
    vectors = [zero, rand, lam.mean, best]
    if donor.long is not None:
        lam_l, best_l = starts(donor.long)
        vectors += [lam_l.mean, best_l]
    runner = EpisodeRunner(body, episode)
    initial = [float(f) for f in runner.evaluate(np.stack(vectors)).fitness]

    code_learning = learning.model_copy(update={"first_in_budget": True})
    seed = design.root_seed

    def learn(start: CmaState, first: np.ndarray | None = None) -> Any:
        use = learning if first is None else code_learning
        return learn_body(body, use, episode, seed, key, start, first=first).result

    r_darwin = learn(darwin)
    r_lamarck = learn(lam)
    r_code = learn(lam, best)
    r_lamarck_l = r_code_l = None
    if donor.long is not None:
        r_lamarck_l = learn(lam_l)
        r_code_l = learn(lam_l, best_l)

    def opt(r: Any, field: str) -> float | int | None:
        return None if r is None else getattr(r, field)

    row: dict[str, float | int | str | None] = {
        "donor": d,
        "child": j,
        "long": int(donor.long is not None),
        "donor_modules": donor.body.n_modules,
        "donor_hinges": donor.body.n_hinges,
        "donor_initial": donor.short.initial,
        "donor_fitness": donor.short.fitness,
        "donor_fitness_long": None if donor.long is None else donor.long.fitness,
        "operator": child.candidate.operator,
        "steps": child.candidate.steps,
        "chain": child.candidate.chain,
        "stratum": child.stratum,
        "distance": child.distance,
        "tree_distance": child.tree_distance,
        "child_modules": body.n_modules,
        "child_hinges": body.n_hinges,
        "mapped_share": mapped_share(body, donor.body),
        "initial_zero": initial[0],
        "initial_random": initial[1],
        "initial_mean": initial[2],
        "initial_best": initial[3],
        "initial_mean_long": initial[4] if donor.long is not None else None,
        "initial_best_long": initial[5] if donor.long is not None else None,
        "learned_darwin": r_darwin.fitness,
        "learned_lamarck": r_lamarck.fitness,
        "learned_code": r_code.fitness,
        "learned_lamarck_long": opt(r_lamarck_l, "fitness"),
        "learned_code_long": opt(r_code_l, "fitness"),
        "code_first": r_code.initial_fitness,
        "code_best_generation": r_code.best_generation,
        "code_first_long": opt(r_code_l, "initial_fitness"),
        "code_best_generation_long": opt(r_code_l, "best_generation"),
        "lamarck_best_generation": r_lamarck.best_generation,
        "darwin_best_generation": r_darwin.best_generation,
        "body": body.to_json(),
        "fingerprint": fingerprint,
        "failed": "",
    }
    return {k: v if isinstance(v, str) else _fmt(v) for k, v in row.items()}


def donor_rows(design: Design, d: int) -> tuple[list[dict[str, str]], dict[str, Any]]:
    """Donor ``d``'s rows (one per child) and what they cost (CPU seconds, wall, load)."""
    from lamarckctl.arithmetic import current

    fingerprint = current().key
    wall0, load0 = time.perf_counter(), os.getloadavg()
    rows: list[dict[str, str]] = []
    child_cpu: list[float] = []
    try:
        donor = learn_donor(design, d)
    except Exception as exc:  # noqa: BLE001 - a donor that cannot be simulated is data
        # No children: the donor's file is written with no rows, so a rerun does not retry it.
        why = " ".join(f"{type(exc).__name__}: {exc}".split())[:300]
        return [], {"donor": d, "long": design.is_long(d), "failed": why, "wall_s": 0.0,
                    "donor_cpu_s": 0.0, "donor_long_cpu_s": 0.0, "child_cpu_s": [],
                    "load_start": list(load0), "load_end": list(os.getloadavg())}  # fmt: skip
    try:
        children = choose_children(design, d, donor.body)
    except ValueError as exc:  # too few viable candidates: data too, like a failed donor
        why = " ".join(f"{type(exc).__name__}: {exc}".split())[:300]
        return [], {"donor": d, "long": design.is_long(d), "failed": why,
                    "wall_s": time.perf_counter() - wall0, "donor_cpu_s": 0.0,
                    "donor_long_cpu_s": 0.0, "child_cpu_s": [], "load_start": list(load0),
                    "load_end": list(os.getloadavg())}  # fmt: skip
    for child in children:
        t0 = time.process_time()
        try:
            rows.append(child_row(design, donor, child, fingerprint))
        except Exception as exc:  # noqa: BLE001 - one child's failure is data, not a crash
            row = dict.fromkeys(COLUMNS, "")
            row.update(
                donor=str(d), child=str(child.index), body=child.body.to_json(),
                distance=repr(child.distance), fingerprint=fingerprint,
                failed=" ".join(f"{type(exc).__name__}: {exc}".split())[:300],
            )  # fmt: skip
            rows.append(row)
        child_cpu.append(time.process_time() - t0)
    cost = {
        "donor": d,
        "long": design.is_long(d),
        "donor_cpu_s": donor.cpu_s,
        "donor_long_cpu_s": donor.long_cpu_s,
        "child_cpu_s": child_cpu,
        "child_params": [BrainLayout(c.body.n_hinges).n_params for c in children],
        "donor_hinges": donor.body.n_hinges,
        "wall_s": time.perf_counter() - wall0,
        "load_start": list(load0),
        "load_end": list(os.getloadavg()),
    }
    return rows, cost


def donor_file(out: Path, d: int) -> Path:
    """The file of donor ``d``'s rows under ``out``."""
    return out / "donors" / f"d{d:03d}.csv"


def _cost_file(out: Path, d: int) -> Path:
    return out / "costs" / f"d{d:03d}.json"


def _atomic_write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


def _write_donor(out: Path, d: int, rows: list[dict[str, str]], cost: dict[str, Any]) -> None:
    import io

    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    # The cost first: a donor counts as done when its rows exist.
    _atomic_write(_cost_file(out, d), json.dumps(cost, indent=2) + "\n")
    _atomic_write(donor_file(out, d), buf.getvalue())


def read_rows(out: Path, failed: bool = False) -> list[dict[str, str]]:
    """Every row of the campaign in ``out``, donor by donor; children that failed only with
    ``failed`` (a file written before the column existed has none)."""
    rows: list[dict[str, str]] = []
    for path in sorted((out / "donors").glob("d*.csv")):
        with path.open(newline="") as fh:
            rows.extend(r for r in csv.DictReader(fh) if failed or not r.get("failed"))
    return rows


def _fingerprint_json() -> dict[str, Any]:
    out = subprocess.run(
        [sys.executable, "-m", "lamarckctl", "fingerprint", "--json"],
        check=True,
        capture_output=True,
        text=True,
    )
    data: dict[str, Any] = json.loads(out.stdout)
    return data


def _check_folder(out: Path, design: Design, allow_mixed: bool) -> None:
    """Write design.json and machine.json, or refuse a rerun that would not give the same rows."""
    from lamarckctl.arithmetic import current

    path = out / "design.json"
    if path.exists():
        theirs = Design.from_json(json.loads(path.read_text()))
        if not theirs.same_rows(design):
            raise SystemExit(
                f"error: {path} holds another design ({theirs}); its rows would not belong "
                "with this run's: use another folder, or the same design"
            )
    out.mkdir(parents=True, exist_ok=True)
    _atomic_write(path, json.dumps(design.to_json(), indent=2) + "\n")
    machine = out / "machine.json"
    key = current().key
    if machine.exists():
        theirs_key = json.loads(machine.read_text()).get("key")
        if theirs_key != key and not allow_mixed:
            raise SystemExit(
                f"error: this machine's arithmetic ({key}) is not the one that started the "
                f"campaign in {out} ({theirs_key}): its rows would differ; run it on a machine "
                "of that fingerprint (`lamarckctl fingerprint`), or pass --allow-mixed-arithmetic"
            )
    else:
        _atomic_write(machine, json.dumps(_fingerprint_json(), indent=2, sort_keys=True) + "\n")


def _init_worker() -> None:
    from lamarckctl.workers.process import pin_threads

    pin_threads()


def run(
    design: Design,
    out: Path,
    workers: int = 2,
    *,
    allow_mixed: bool = False,
    on_donor: Callable[[int, Path], None] | None = None,
    compute: Callable[[Design, int], tuple[list[dict[str, str]], dict[str, Any]]] | None = None,
) -> list[int]:
    """Compute every donor of ``design`` whose file is missing under ``out``; return them.

    Each donor's rows and cost are written as soon as it ends (``on_donor(d, file)`` is then
    called), so an interrupted campaign keeps its finished donors and a rerun continues.
    ``workers`` processes (``spawn``, BLAS on one thread each) share the donors; 1 runs them
    here. The rows do not depend on ``workers``. ``compute`` replaces :func:`donor_rows` (a
    module-level function, so that workers can import it: the tests' stand-in).
    """
    compute = donor_rows if compute is None else compute
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    _check_folder(out, design, allow_mixed)
    todo = [d for d in range(design.n_donors) if not donor_file(out, d).exists()]

    def done(d: int, rows: list[dict[str, str]], cost: dict[str, Any]) -> None:
        _write_donor(out, d, rows, cost)
        print(
            f"transfer: donor {d} done ({len(rows)} children, {cost['wall_s']:.0f} s)",
            file=sys.stderr,
        )
        if on_donor is not None:
            on_donor(d, donor_file(out, d))

    if workers == 1 or not todo:
        for d in todo:
            done(d, *compute(design, d))
        return todo
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker) as pool:
        pending: dict[Future[Any], int] = {}
        queue: Iterator[int] = iter(todo)
        # At most `workers` donors in flight, submitted in order, so an interrupted campaign
        # holds the first donors (and the long ones, every long_every-th, in proportion).
        for d in queue:
            pending[pool.submit(compute, design, d)] = d
            if len(pending) >= workers:
                break
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                d = pending.pop(fut)
                done(d, *fut.result())
                nxt = next(queue, None)
                if nxt is not None:
                    pending[pool.submit(compute, design, nxt)] = nxt
    return todo


def _commit_hook(command: str) -> Callable[[int, Path], None]:
    def hook(d: int, path: Path) -> None:
        env = {**os.environ, "TRANSFER_DONOR": str(d), "TRANSFER_FILE": str(path)}
        subprocess.run(command, shell=True, check=False, env=env)

    return hook


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path, help="the campaign's folder (created when missing)")
    defaults = Design()
    ap.add_argument("--donors", type=int, default=defaults.n_donors, help="donors 0..N-1")
    ap.add_argument("--children", type=int, default=defaults.children, help="per donor")
    ap.add_argument("--seed", type=int, default=defaults.root_seed, help="the root seed")
    ap.add_argument("--preset", default=defaults.preset, help="learning and episode settings")
    ap.add_argument("--long-budget", type=int, default=defaults.long_budget)
    ap.add_argument("--long-every", type=int, default=defaults.long_every)
    ap.add_argument("--workers", type=int, default=2, help="worker processes (1: inline)")
    ap.add_argument(
        "--on-donor",
        help="a shell command run after each donor's files are written "
        "(TRANSFER_DONOR and TRANSFER_FILE name them), e.g. a git commit",
    )
    ap.add_argument("--allow-mixed-arithmetic", action="store_true")
    args = ap.parse_args(argv)
    design = replace(
        defaults,
        n_donors=args.donors,
        children=args.children,
        root_seed=args.seed,
        preset=args.preset,
        long_budget=args.long_budget,
        long_every=args.long_every,
    )
    hook = _commit_hook(args.on_donor) if args.on_donor else None
    t0 = time.perf_counter()
    mixed = args.allow_mixed_arithmetic
    ran = run(design, args.out, args.workers, allow_mixed=mixed, on_donor=hook)
    print(
        f"transfer: {len(ran)} donors computed in {time.perf_counter() - t0:.0f} s; "
        f"{len(read_rows(args.out))} rows in {args.out}",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
