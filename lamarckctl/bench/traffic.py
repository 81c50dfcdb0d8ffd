"""What travels between the driver and its workers per lifetime at P = 2172, and the driver's CPU.

Part of ``bench workers``. Two lifetimes of the 12-hinge body (P = 2172, ``bench learn``'s), the
paper's CMA-ES population of 20, short episodes: a Darwinian one from the default start, and a
Lamarckian child of the same body that inherits its final state through the store (every
parameter corresponds, so its start C is the parent's whole learned C). Each is measured two
ways, side by side in one run:

- ``dense``: as before workers encoded results: the task without an encoding, the result
  carrying both CMA states as float64 arrays, the store encoding them when the driver writes
  the result (and rebuilding the inherited start C to check it);
- ``encoded``: as the driver runs now: the result carries the final state in the store's own
  encoding (``final_row``), the driver writes bytes.

Per condition and way: ``task_bytes`` and ``result_bytes`` (the pickled size, what a back end
moves), ``task_cpu_s`` (driver CPU to build the task: read the donor's final from the store
and map it), ``result_cpu_s`` (driver CPU per result: unpickle it and write it to the store,
the best of a few repeats, each into a fresh store), and ``worker_encode_s`` (worker CPU to
encode the final state, ``encoded`` only). Byte counts do not depend on the machine's load; CPU
seconds do, so compare the two ways measured in the same run.
"""

from __future__ import annotations

import pickle
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from lamarckctl.config import EpisodeSettings, ExperimentConfig, LearningSettings

__all__ = ["TrafficPlan", "TrafficRow", "FULL_TRAFFIC", "QUICK_TRAFFIC", "measure_traffic"]


@dataclass(frozen=True)
class TrafficPlan:
    """The lifetimes' budget and episode length, and how often a result is written."""

    budget: int
    settle_steps: int
    active_steps: int
    repeats: int = 3


#: 1000 episodes: the paper's budget (50 CMA generations), so the final C is what a paper-scale
#: lifetime hands over; episodes are short since only the states matter here.
FULL_TRAFFIC = TrafficPlan(budget=1000, settle_steps=20, active_steps=30)
QUICK_TRAFFIC = TrafficPlan(budget=40, settle_steps=20, active_steps=30, repeats=2)


@dataclass(frozen=True)
class TrafficRow:
    """One condition, one way (see the module docstring)."""

    condition: str
    way: str
    n_params: int
    start_codec: str
    final_codec: str
    task_bytes: int
    result_bytes: int
    task_cpu_s: float
    result_cpu_s: float
    worker_encode_s: float | None


def _pickled(value: Any) -> bytes:
    return pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)


def _new_individual(loop: Any, plan: Any, result: Any, start_row: Any, slot: int) -> Any:
    """The :class:`NewIndividual` the run loop writes for ``result`` (as its ``_commit`` does)."""
    from lamarckctl.body.descriptors import descriptors
    from lamarckctl.store.records import LearningCurve, NewIndividual, NewParentLink

    body = plan.body
    links = [
        NewParentLink(loop._parents[link.parent].id, link.role, link.donor, 0, 0.0)
        for link in plan.parents
    ]
    encoded = result.final_row is not None
    return NewIndividual(
        run_id=loop.run.id,
        generation=plan.key.generation,
        slot=slot,
        origin=plan.origin,
        genotype=body.to_json(),
        genotype_hash=body.hash,
        n_modules=body.n_modules,
        n_hinges=body.n_hinges,
        n_params=result.best_params.shape[0],
        descriptors=descriptors(body),
        viable=True,
        fitness=result.fitness,
        initial_fitness=result.initial_fitness,
        parents=links,
        start_state=result.start_state,
        final_state=result.final_state,
        start_row=start_row if encoded else None,
        final_row=result.final_row,
        curve=LearningCurve(result.curve_best, result.curve_mean),
        best_params=result.best_params,
    )


def _dense_start_cpu_s(loop: Any, plan: Any) -> float:
    """Driver CPU to build a task's start as before: the donor's final read dense, mapped."""
    from lamarckctl.evolve import inherit
    from lamarckctl.store.records import Phase

    t0 = time.process_time()
    if plan.donor is not None:
        donor = loop._parents[plan.donor]
        state = loop.store.get_cma_state(donor.id, Phase.FINAL)
        inherit(
            plan.body,
            plan.body,
            state,
            mode="lamarck",
            sigma0=loop.config.learning.sigma0,
            joint_velocity_inputs=loop.config.episode.joint_velocity_inputs,
        )
    return time.process_time() - t0


def measure_traffic(plan: TrafficPlan, say: Any = lambda _line: None) -> list[TrafficRow]:
    """Run the two lifetimes of ``plan`` and measure both ways (see the module docstring)."""
    import socket

    from lamarckctl.bench.learn import twelve_hinge_body
    from lamarckctl.driver.run_loop import RunLoop
    from lamarckctl.evolve import Key, Plan
    from lamarckctl.evolve.plans import ParentLink
    from lamarckctl.origins import Origin, Role
    from lamarckctl.store.api import Store
    from lamarckctl.store.records import PopulationEntry
    from lamarckctl.workers.lifetime import encode_final_state, run_lifetime

    body = twelve_hinge_body()
    learning = LearningSettings(budget=plan.budget)
    episode = EpisodeSettings(settle_steps=plan.settle_steps, active_steps=plan.active_steps)
    config = ExperimentConfig(learning=learning, episode=episode)
    parent = Plan(Key(0, 0), Origin.INIT, body)
    donor = ParentLink(Key(0, 0), Role.MUTATION, True, 0, 0.0)
    child = Plan(Key(1, 0), Origin.MUTATION, body, (donor,))
    rows: list[TrafficRow] = []
    with tempfile.TemporaryDirectory() as tmp, Store.open(Path(tmp) / "t.db", create=True) as st:
        exp = st.create_experiment("traffic", config.to_dict())
        run = st.create_run(exp.id, "lamarck", False, seed=1)
        loop = RunLoop(st, st.claim_run(run.id, socket.gethostname(), 0), config)
        for condition, p in (("darwin", parent), ("lamarck", child)):
            say(f"{condition}: a lifetime of {plan.budget} episodes at P = 2172")
            loop.generation = p.key.generation
            task_cpu = dense_task_cpu = float("inf")
            for _ in range(plan.repeats):  # best of a few: the first call also imports
                loop._pending.append(p)
                t0 = time.process_time()
                task = loop.next_task()
                task_cpu = min(task_cpu, time.process_time() - t0)
                dense_task_cpu = min(dense_task_cpu, _dense_start_cpu_s(loop, p))
            assert task is not None and task.encoding is not None
            start_row = loop._start_rows.pop(p.key.slot)
            dense_task = replace(task, encoding=None)
            dense = run_lifetime(dense_task)
            assert dense.ok and dense.start_state is not None and dense.final_state is not None
            assert dense.best_params is not None
            t0 = time.process_time()
            final_row = encode_final_state(task.encoding, dense.start_state, dense.final_state)
            encode_s = time.process_time() - t0
            light = replace(dense, start_state=None, final_state=None, final_row=final_row)
            slot = 1
            for way, t, result, build_s in (
                ("dense", dense_task, dense, dense_task_cpu),
                ("encoded", task, light, task_cpu),
            ):
                data = _pickled(result)
                best = float("inf")
                for _ in range(plan.repeats):
                    slot += 1  # a fresh slot per write: the rows are written anew every time
                    t0 = time.process_time()
                    back = pickle.loads(data)
                    st.add_individual(_new_individual(loop, p, back, start_row, slot))
                    best = min(best, time.process_time() - t0)
                rows.append(
                    TrafficRow(
                        condition=condition,
                        way=way,
                        n_params=int(dense.best_params.shape[0]),
                        start_codec=start_row.cov_codec,
                        final_codec=final_row.cov_codec,
                        task_bytes=len(_pickled(t)),
                        result_bytes=len(data),
                        task_cpu_s=build_s,
                        result_cpu_s=best,
                        worker_encode_s=encode_s if way == "encoded" else None,
                    )
                )
            if condition == "darwin":  # the parent the Lamarckian child inherits from
                iid = st.add_individual(_new_individual(loop, p, light, start_row, 0))
                st.commit_generation(run.id, 0, [PopulationEntry(iid, rank=0)])
                loop._parents = {Key(0, 0): st.get_individual(iid)}
    return rows
