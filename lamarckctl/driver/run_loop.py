"""One run's evolution, step by step, between the store and the workers (SPEC §6–7, §11).

A :class:`RunLoop` turns the run's state in the store into lifetime tasks, and lifetime
results back into store writes: one transaction per finished individual, one per generation
boundary. It never keeps anything the store does not have: the generation in progress, the
population it descends from and every donor's learned state are read from the store, so a
resumed run continues exactly where the stored one stopped and inherits exactly what an
uninterrupted run would have (every random draw is derived from the seed, so replanning a
generation gives the same individuals).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from dataclasses import replace
from typing import Any

import numpy as np

from lamarckctl.body.descriptors import descriptors
from lamarckctl.body.tree import Body
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.config import ExperimentConfig
from lamarckctl.driver.lineage import Lineage
from lamarckctl.driver.progress import NullProgress, Progress
from lamarckctl.errors import RunStateError
from lamarckctl.evolve import (
    Candidate,
    Key,
    Plan,
    Standing,
    SurvivorSettings,
    close_generation,
    contestant,
    inherit,
    initial_plans,
    make_offspring,
    transfer_weight,
)
from lamarckctl.evolve.inheritance import correspondence
from lamarckctl.learn.state import CmaState, default_state
from lamarckctl.seeding import Purpose, rng_for
from lamarckctl.store.api import Store
from lamarckctl.store.codecs import IDENTITY_CODEC, INHERITED_CODEC
from lamarckctl.store.encoding import (
    FactoredCov,
    PackedChain,
    StateRow,
    inherited_chain,
    is_identity,
    state_row,
)
from lamarckctl.store.records import (
    IndividualRecord,
    IndividualStatus,
    LearningCurve,
    NewIndividual,
    NewParentLink,
    PopulationEntry,
    RunRecord,
)
from lamarckctl.workers.lifetime import default_start_state
from lamarckctl.workers.tasks import Encoding, LifetimeResult, LifetimeTask

__all__ = ["RunLoop", "standing"]

Critical = Callable[[], AbstractContextManager[None]]


def standing(rec: IndividualRecord) -> Standing:
    """Where a stored individual stands in selection (SPEC §7): viable, non-viable or failed.

    A failed lifetime has no fitness; it ranks below every other individual, so it can never
    survive while another competes, and never becomes a parent or a donor.
    """
    if rec.status is IndividualStatus.FAILED or rec.fitness is None:
        return Standing.FAILED
    if rec.status is IndividualStatus.NONVIABLE:
        return Standing.NONVIABLE
    return Standing.VIABLE


def _candidate(rec: IndividualRecord, kept: tuple[float, float | None] | None = None) -> Candidate:
    return Candidate(
        Key(rec.generation, rec.slot), standing(rec), rec.fitness, tuple(rec.descriptors), kept
    )


class RunLoop:
    """Drives one run: plans generations, builds tasks, commits results and boundaries.

    Args:
        store: the open store; this process must have claimed the run.
        run: the run's record.
        config: the experiment's resolved config.
        progress: receives progress events.
        critical: makes a store write uninterruptible by Ctrl-C (see ``driver.interrupts``).
    """

    def __init__(
        self,
        store: Store,
        run: RunRecord,
        config: ExperimentConfig,
        progress: Progress | None = None,
        critical: Critical | None = None,
    ) -> None:
        self.store = store
        self.run = run
        self.config = config
        self.condition = run.condition
        self.progress = progress or NullProgress()
        self._critical: Critical = critical or nullcontext
        self._selection = SurvivorSettings(
            mu=config.evolution.mu,
            novelty=run.novelty,
            k=config.novelty.k,
            nonviable=config.evolution.nonviable,
            scope=config.novelty.scope,
            archive=config.novelty.archive,
        )
        self._lineage = (
            Lineage(store, run.seed, run.inheritance.value, config)
            if config.learning.first_candidate == "lineage"
            else None
        )
        self._kept: dict[Key, tuple[float, float | None]] = {}  # P(g-1)'s scores, by key
        self.generation = -1
        self.finished = False
        self._plans: dict[int, Plan] = {}
        self._pending: deque[Plan] = deque()
        self._in_flight: set[int] = set()
        self._committed: dict[int, int] = {}  # slot -> individual id, this generation
        self._start_rows: dict[int, StateRow] = {}  # slot -> its start's row, while in flight
        self._parents: dict[Key, IndividualRecord] = {}  # P(g-1) by key
        # The arithmetic workers must have (the run's fingerprint), or None when a mix was
        # allowed; set by the driver. The run's own key, to notice a mix as it happens.
        self.arithmetic: str | None = None
        self.run_fingerprint: str | None = None
        self._workers: dict[tuple[str, str], int] = {}  # (fingerprint, host) -> worker id
        self._mixed = False

    @property
    def run_id(self) -> int:
        return self.run.id

    @property
    def label(self) -> str:
        return f"run {self.run.id} ({self.condition.label}, seed {self.run.seed})"

    # -- starting ------------------------------------------------------------------------------
    def begin(self) -> None:
        """Pick up the run where the store has it: the generation after the last committed."""
        last = self.store.last_complete_generation(self.run.id)
        generations = self.config.evolution.generations
        self.progress.run_started(
            self.run.id, self.condition.label, 0 if last is None else last + 1, generations
        )
        if last is not None and last >= generations:
            self.finished = True
            return
        self._start_generation(0 if last is None else last + 1)

    def _start_generation(self, g: int) -> None:
        self.generation = g
        ev = self.config.evolution
        if g == 0:
            self._parents = {}
            plans = initial_plans(
                self.run.seed, self.config.body.init_depths, self.config.body.init_per_depth
            )
        else:
            members = self.store.population(self.run.id, g - 1)
            records = [self.store.get_individual(e.individual_id) for e in members]
            self._parents = {Key(r.generation, r.slot): r for r in records}
            self._kept = {
                Key(r.generation, r.slot): (e.novelty, e.combined_fitness)
                for e, r in zip(members, records, strict=True)
                if e.novelty is not None
            }
            # Tournaments rank P(g-1) by the scores it was selected with (SPEC §7).
            contestants = [
                contestant(
                    Key(r.generation, r.slot),
                    standing(r),
                    r.fitness,
                    e.combined_fitness,
                    self._selection,
                )
                for e, r in zip(members, records, strict=True)
            ]
            bodies = {Key(r.generation, r.slot): Body.from_json(r.genotype) for r in records}
            plans = make_offspring(
                g,
                contestants,
                bodies,
                self.run.seed,
                ev.n_mutation,
                ev.n_crossover,
                ev.tournament_size,
            )
        self._plans = {p.key.slot: p for p in plans}
        self._pending.clear()
        self._in_flight.clear()
        self._start_rows.clear()
        self._committed = {}
        for rec in self.store.individuals(self.run.id, generation=g):
            plan = self._plans.get(rec.slot)
            if plan is None or plan.body.hash != rec.genotype_hash:
                raise RunStateError(
                    f"{self.label}: the stored individual {rec.id} (generation {g}, slot "
                    f"{rec.slot}) is not what this lamarckctl plans there; the store was written "
                    "by another version or config, so it cannot be resumed"
                )
            self._committed[rec.slot] = rec.id
        todo = [p for p in plans if p.key.slot not in self._committed]
        self.progress.generation_started(self.run.id, g, len(todo), len(plans))
        for plan in todo:
            if plan.body.viable:
                self._pending.append(plan)
            else:
                # Non-viable: fitness 0 without learning or simulation (SPEC §1.2).
                with self._critical():
                    self._commit(plan, None)
        self._maybe_close_generation()

    # -- tasks ---------------------------------------------------------------------------------
    @property
    def has_pending(self) -> bool:
        return bool(self._pending)

    @property
    def in_flight(self) -> int:
        return len(self._in_flight)

    def next_task(self) -> LifetimeTask | None:
        """The next lifetime to run, or None; its start state is read from the store now.

        The task asks the worker to encode the final state for the store; the start's row is
        built here, from what the driver hands over, and kept until the result arrives.
        """
        if not self._pending:
            return None
        plan = self._pending.popleft()
        self._in_flight.add(plan.key.slot)
        start, chain, row = self._start(plan)
        self._start_rows[plan.key.slot] = row
        first = None
        if self._lineage is not None:
            donor = None if plan.donor is None else self._parents[plan.donor]
            first = self._lineage.for_plan(plan, donor)
        return LifetimeTask(
            run_id=self.run.id,
            key=plan.key,
            body_json=plan.body.to_json(),
            start_state=start,
            learning=self.config.learning,
            episode=self.config.episode,
            root_seed=self.run.seed,
            encoding=Encoding(self.config.store.codec, chain),
            arithmetic=self.arithmetic,
            first_candidate=first,
        )

    def _start(self, plan: Plan) -> tuple[CmaState | None, PackedChain | None, StateRow]:
        """(the task's start state, its covariance for the worker's encoding, its store row).

        The row is what the store writes for the start the lifetime will capture (SPEC §5:
        the start with its generator's state before the first draw, SPEC §11): ``identity``
        for the default start and a start whose C is the identity (``lamarck-mean``),
        ``inherited`` for any other inherited start — its C is the donor's stored final
        mapped, which the store rebuilds with the same function.
        """
        learning, seed, key = self.config.learning, self.run.seed, plan.key
        rng = rng_for(seed, key.generation, key.slot, Purpose.LEARNING)
        rng_state = dict(rng.bit_generator.state)
        inherited = self._start_state(plan)
        if inherited is None:
            dim = BrainLayout(plan.body.n_hinges, self.config.episode.joint_velocity_inputs)
            default = default_start_state(learning, seed, key, dim.n_params)
            started = replace(default, rng_state=rng_state)
            return None, None, state_row(started, "start", IDENTITY_CODEC, None, 0.0)
        state, chain = inherited
        started = replace(state, rng_state=rng_state)
        if is_identity(state.cov):
            return state, None, state_row(started, "start", IDENTITY_CODEC, None, 0.0)
        row = state_row(started, "start", INHERITED_CODEC, None, 0.0)
        return state, PackedChain.pack(chain, state.cov), row

    def _start_state(self, plan: Plan) -> tuple[CmaState, FactoredCov] | None:
        """The inherited start, from the donor's state in the store (SPEC §6); else None.

        With the start, its C in the factored form the store rebuilds it in (the donor's
        stored final, mapped). None means the default start (the worker builds it, with the
        configured start mean): every Darwinian offspring, a donor without a learned state, and
        an offspring that its mode gives nothing of its donor's (``lamarck-gated`` beyond the
        threshold, ``lamarck-scaled`` with a weight of 0).
        """
        mode = self.condition.inheritance
        if mode == "darwin" or plan.donor is None:
            return None
        modes = self.config.inheritance
        donor = self._parents[plan.donor]
        if donor.status is not IndividualStatus.OK or not donor.viable:
            return self._no_donor_state(plan)  # no learned distribution (SPEC §6)
        distance = next(link.descriptor_distance for link in plan.parents if link.donor)
        if transfer_weight(mode, distance, threshold=modes.threshold, scale=modes.scale) == 0.0:
            return None
        final = self.store.final_state_factored(donor.id)
        if final is None:
            return self._no_donor_state(plan)
        state, factored = final
        if modes.precision == "float16":
            # The authors' code stores the state it hands on as float16 (SPEC §12.1).
            state = replace(
                state,
                mean=state.mean.astype(np.float16).astype(np.float64),
                sigma=float(np.float16(state.sigma)),
            )
        best = self.store.best_params(donor.id) if mode == "lamarck-best" else None
        if mode == "lamarck-best" and best is None:
            return None
        donor_body = Body.from_json(donor.genotype)
        jv = self.config.episode.joint_velocity_inputs
        start = inherit(
            plan.body,
            donor_body,
            state,
            mode=mode,
            sigma0=self.config.learning.sigma0,
            joint_velocity_inputs=jv,
            best_params=best,
            distance=distance,
            threshold=modes.threshold,
            scale=modes.scale,
            rule=modes.correspondence,
            identity_cov=modes.covariance == "identity",
            sigma_target=self._sigma_target,
        )
        idx_c, idx_d = correspondence(
            plan.body, donor_body, joint_velocity_inputs=jv, rule=modes.correspondence
        )
        return start, inherited_chain(factored, start.cov, idx_c, idx_d)

    @property
    def _sigma_target(self) -> float | None:
        """What an inherited sigma is blended towards: None = sigma0 (SPEC §6), or 1.0."""
        return 1.0 if self.config.inheritance.sigma_blend == "one" else None

    def _no_donor_state(self, plan: Plan) -> tuple[CmaState, FactoredCov] | None:
        """A Lamarckian child of a donor without a learned state: the default start, except
        that the authors' sigma blend hands on sigma 1.0 (SPEC §12.1)."""
        target = self._sigma_target
        if target is None:
            return None
        dim = BrainLayout(plan.body.n_hinges, self.config.episode.joint_velocity_inputs).n_params
        return default_state(dim, target), FactoredCov.identity(dim)

    # -- results -------------------------------------------------------------------------------
    def accept(self, result: LifetimeResult) -> None:
        """Commit one finished lifetime; closes the generation when it was the last one."""
        slot = result.key.slot
        if result.key.generation != self.generation or slot not in self._in_flight:
            return  # a stale result (e.g. from before a failure of this run): ignore it
        self._in_flight.discard(slot)
        start_row = self._start_rows.pop(slot, None)
        with self._critical():
            self._commit(self._plans[slot], result, start_row)
        if result.status == "failed":
            self.progress.message(
                f"{self.label}: individual g{self.generation} slot {slot} failed: {result.reason}"
            )
        self._maybe_close_generation()

    def _commit(
        self, plan: Plan, result: LifetimeResult | None, start_row: StateRow | None = None
    ) -> None:
        body = plan.body
        viable = body.viable
        n_params = (
            BrainLayout(body.n_hinges, self.config.episode.joint_velocity_inputs).n_params
            if viable
            else 0
        )
        links = [
            NewParentLink(
                parent_id=self._parents[link.parent].id,
                role=link.role,
                donor=link.donor,
                tree_edit_distance=link.tree_edit_distance,
                descriptor_distance=link.descriptor_distance,
            )
            for link in plan.parents
        ]
        common: dict[str, Any] = dict(
            run_id=self.run.id,
            generation=plan.key.generation,
            slot=plan.key.slot,
            origin=plan.origin,
            genotype=body.to_json(),
            genotype_hash=body.hash,
            n_modules=body.n_modules,
            n_hinges=body.n_hinges,
            n_params=n_params,
            descriptors=descriptors(body),
            viable=viable,
            parents=links,
        )
        if result is not None:
            common["worker_id"] = self._worker_id(result)
        if result is None:
            new = NewIndividual(**common, status=IndividualStatus.NONVIABLE, fitness=0.0)
        elif not result.ok:
            new = NewIndividual(
                **common, status=IndividualStatus.FAILED, reason=result.reason, wall_s=result.wall_s
            )
        else:
            # An encoded final comes with the start row built with its task; a result with
            # dense states (a task without an encoding) is encoded by the store.
            encoded = result.final_row is not None
            new = NewIndividual(
                **common,
                status=IndividualStatus.OK,
                initial_fitness=result.initial_fitness,
                fitness=result.fitness,
                contacts=result.contacts,
                height_penalty=result.height_penalty,
                wall_s=result.wall_s,
                start_state=result.start_state,
                final_state=result.final_state,
                start_row=start_row if encoded else None,
                final_row=result.final_row,
                curve=LearningCurve(result.curve_best, result.curve_mean),
                best_params=result.best_params,
            )
        self._committed[plan.key.slot] = self.store.add_individual(new)
        status = new.status.value if hasattr(new.status, "value") else str(new.status)
        self.progress.individual_done(
            self.run.id, plan.key.generation, plan.key.slot, status, new.fitness
        )

    def _worker_id(self, result: LifetimeResult) -> int | None:
        """The store's row for the worker that computed ``result`` (made on first sight)."""
        if result.fingerprint is None or result.fingerprint_payload is None:
            return None
        host = result.host or "unknown"
        known = self._workers.get((result.fingerprint, host))
        if known is not None:
            return known
        from lamarckctl.arithmetic import Fingerprint

        fp = Fingerprint(result.fingerprint, result.fingerprint_payload)
        wid = self.store.worker_for(self.run.id, fp.key, fp.summary, fp.payload, host)
        self._workers[(fp.key, host)] = wid
        if fp.key != self.run_fingerprint and not self._mixed:
            self.store.mark_arithmetic_mixed(self.run.id)  # only reached when a mix is allowed
            self._mixed = True
        return wid

    # -- generation boundary -------------------------------------------------------------------
    def _maybe_close_generation(self) -> None:
        if self._pending or self._in_flight or len(self._committed) < len(self._plans):
            return
        with self._critical():
            self._close_generation()
        if self.generation >= self.config.evolution.generations:
            self.finished = True
        else:
            self._start_generation(self.generation + 1)

    def _close_generation(self) -> None:
        """Score P(g-1) ∪ O(g), select P(g) (:func:`close_generation`), commit it atomically."""
        g = self.generation
        offspring = self.store.individuals(self.run.id, generation=g)
        parents = list(self._parents.values())
        candidates = parents + offspring
        ids = {Key(c.generation, c.slot): c.id for c in candidates}
        taken = set(ids.values())
        others = np.array(
            [
                e.descriptors
                for e in self.store.archive(self.run.id)
                if e.individual_id not in taken
            ],
            dtype=float,
        )
        outcome = close_generation(
            [_candidate(r, self._kept.get(Key(r.generation, r.slot))) for r in parents],
            [_candidate(r) for r in offspring],
            others,
            self._selection,
        )
        entries = [
            PopulationEntry(
                individual_id=ids[s.key],
                rank=rank,
                novelty=s.novelty,
                combined_fitness=s.combined,
            )
            for rank, s in enumerate(outcome.survivors)
        ]
        self.store.commit_generation(self.run.id, g, entries, [r.id for r in offspring])
        if self.config.store.covariance != "all":
            self.store.prune_covariances(self.run.id, self.config.store.covariance)
            self.store.reclaim_space()  # the file shrinks, not only the live data
        by_key = {Key(c.generation, c.slot): c for c in candidates}
        fit = [by_key[s.key].fitness for s in outcome.survivors]
        real = [float(f) for f in fit if f is not None]
        self.progress.generation_done(
            self.run.id,
            g,
            max(real) if real else None,
            float(np.mean(real)) if real else None,
        )
