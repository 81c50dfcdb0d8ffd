"""Helpers of the driver tests: a tiny experiment, stores, and a store snapshot to compare.

Imported by the tests (pytest puts this directory on sys.path) and by the kill script.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from lamarckctl.config import config_from_mapping
from lamarckctl.driver import Driver
from lamarckctl.store.api import Store
from lamarckctl.workers import InlineWorkers

#: Smaller than the test preset: 4 + 2 × 4 individuals per run, one CMA generation each.
#: Depths 3 and 4 give mostly viable bodies, so learning and inheritance really happen.
TINY = {
    "body": {"init_depths": [3, 4], "init_per_depth": 2},
    "evolution": {"mu": 4, "lambda": 4, "n_mutation": 3, "n_crossover": 1, "generations": 2},
    "learning": {"budget": 4, "popsize": 4},
    "episode": {"settle_steps": 20, "active_steps": 100},
}
#: Two Lamarckian runs (inheritance read from the store), one with novelty, one without.
CONDITIONS = (("lamarck", True, 3), ("lamarck", False, 3))
#: Two runs of the modes whose start depends on the donor–child distance (docs/inheritance.md).
MODES = (("lamarck-gated", True, 3), ("lamarck-scaled", False, 3))
#: Their parameters: a gate and a scale near the distances TINY's offspring have, so that some
#: offspring are gated in and others out, and the scaled weights spread over (0, 1).
MODES_CONFIG = {"inheritance": {"threshold": 0.2, "scale": 0.2}}


def _norm(value):
    """A value in a form where equal bits compare equal (NaN included)."""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else value.hex()
    if isinstance(value, list | tuple):
        return tuple(_norm(v) for v in value)
    if hasattr(value, "value") and not isinstance(value, int | str):  # str enums
        return value.value
    return value


def _state(state):
    if state is None:
        return None
    return (
        state.mean.tobytes(),
        state.sigma.hex(),
        state.cov.tobytes(),
        state.p_sigma.tobytes(),
        state.p_c.tobytes(),
        state.generation,
        json.dumps(state.rng_state, sort_keys=True, default=str),
    )


def snapshot(path: Path, states: bool = True) -> dict:
    """Everything a run computed, keyed by (condition, seed) and (generation, slot).

    Ids, timings, hosts and wall times are left out: they legitimately differ between an
    interrupted and an uninterrupted run.
    """
    out = {}
    with Store.open(path, readonly=True) as st:
        for run in st.list_runs():
            inds = st.individuals(run.id)
            key = {i.id: (i.generation, i.slot) for i in inds}
            data = {"status": run.status.value, "generation": run.current_generation}
            data["individuals"] = {
                key[i.id]: _norm(
                    (
                        i.origin,
                        i.genotype,
                        i.genotype_hash,
                        i.status,
                        i.reason,
                        i.viable,
                        i.n_modules,
                        i.n_hinges,
                        i.n_params,
                        i.initial_fitness,
                        i.fitness,
                        i.contacts,
                        i.height_penalty,
                        list(i.descriptors),
                    )
                )
                for i in inds
            }
            data["parents"] = {
                key[i.id]: sorted(
                    _norm(
                        (
                            p.role,
                            key[p.parent_id],
                            p.donor,
                            p.tree_edit_distance,
                            p.descriptor_distance,
                        )
                    )
                    for p in st.parents(i.id)
                )
                for i in inds
            }
            if states:
                data["cma"] = {
                    key[i.id]: (
                        _state(st.get_cma_state(i.id, "start")),
                        _state(st.get_cma_state(i.id, "final")),
                    )
                    for i in inds
                }
            curves = {}
            for i in inds:
                c = st.learning_curve(i.id)
                p = st.best_params(i.id)
                curves[key[i.id]] = (
                    None if c is None else (c.best.tobytes(), c.mean.tobytes()),
                    None if p is None else p.tobytes(),
                )
            data["curves"] = curves
            gens = -1 if run.current_generation is None else run.current_generation
            data["populations"] = [
                [
                    _norm((e.rank, key[e.individual_id], e.novelty, e.combined_fitness))
                    for e in st.population(run.id, g)
                ]
                for g in range(gens + 1)
            ]
            data["archive"] = sorted(
                (key[e.individual_id], e.generation) for e in st.archive(run.id)
            )
            out[(run.inheritance.value, run.novelty, run.seed)] = data
    return out


def make_store(path: Path, conditions=CONDITIONS, overrides: dict | None = None) -> list[int]:
    """A new store with one tiny experiment and its runs (status created); the run ids."""
    cfg = config_from_mapping({**TINY, **(overrides or {})}, "test")
    with Store.open(path, create=True) as st:
        exp = st.create_experiment("tiny", cfg.to_dict())
        return [st.create_run(exp.id, inh, nov, seed).id for inh, nov, seed in conditions]


def drive(path: Path, run_ids=None, workers=None, progress=None):
    """Drive runs (default: every unfinished one) in this process; the outcomes."""
    with Store.open(path) as st:
        ids = run_ids or [r.id for r in st.list_runs() if r.status.value != "done"]
        with workers or InlineWorkers() as pool:
            return Driver(st, pool, progress).run(ids)


# -- processes, for the tests of what a driver leaves behind when it dies ------------------------
def _process_table() -> dict[int, tuple[str, int]]:
    """pid -> (state, parent pid) of every process, from /proc (Linux)."""
    table = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue  # it ended while we looked
        fields = stat[stat.rindex(")") + 2 :].split()
        table[int(entry.name)] = (fields[0], int(fields[1]))
    return table


def descendants(pid: int) -> set[int]:
    """Every living process below ``pid`` (children, their children, ...)."""
    table = _process_table()
    found: set[int] = set()
    frontier = [pid]
    while frontier:
        parent = frontier.pop()
        for child, (state, ppid) in table.items():
            if ppid == parent and child not in found and state != "Z":
                found.add(child)
                frontier.append(child)
    return found


def alive(pids: set[int]) -> set[int]:
    """The processes among ``pids`` still running (a zombie has ended, only waits to be reaped)."""
    table = _process_table()
    return {p for p in pids if p in table and table[p][0] != "Z"}
