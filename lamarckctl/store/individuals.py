"""Individuals in the store: one transaction per finished individual, and reads of its parts.

An individual's row carries its scalars (genotype, counts, descriptors, fitness, ...); its
parent links, CMA states, learning curve and best parameters live in their own tables and are
read on demand, so listing a generation never loads a covariance matrix.

Inheritance must read a donor's final state back through :meth:`IndividualsMixin.get_cma_state`
(never from the driver's memory): then a resumed run inherits exactly what an uninterrupted one
did, whatever the covariance codec. How covariances are encoded, and start covariances rebuilt
instead of stored, is :mod:`lamarckctl.store.covariance`.
"""

from __future__ import annotations

import json

import numpy as np
from sqlalchemy import select
from sqlalchemy.orm import Session

from lamarckctl.errors import NotFoundError, StoreError
from lamarckctl.learn.state import CmaState
from lamarckctl.store.base import from_db_time
from lamarckctl.store.codecs import STORED_CODECS, VECTOR_DTYPE, decode_vector, encode_vector
from lamarckctl.store.covariance import CovariancesMixin
from lamarckctl.store.encoding import StateRow
from lamarckctl.store.models import (
    BestParams,
    CmaStateRow,
    Individual,
    LearningCurvePoint,
    ParentLink,
)
from lamarckctl.store.records import (
    DESCRIPTOR_COLUMNS,
    MAX_INTEGER,
    CmaStorage,
    IndividualRecord,
    IndividualStatus,
    LearningCurve,
    NewIndividual,
    Origin,
    ParentLinkRecord,
    Phase,
    Role,
)

__all__ = ["IndividualsMixin"]

# The parent roles each origin must come with (SPEC §1.5).
_ROLES = {
    Origin.INIT: (),
    Origin.MUTATION: (Role.MUTATION,),
    Origin.CROSSOVER: (Role.CROSSOVER_A, Role.CROSSOVER_B),
}


def _check_state(state: CmaState, phase: Phase) -> None:
    n = state.dim
    for name in ("p_sigma", "p_c"):
        if np.shape(getattr(state, name)) != (n,):
            raise StoreError(f"{phase.value} CMA state: {name} is not ({n},)")
    if np.shape(state.cov) != (n, n):
        raise StoreError(f"{phase.value} CMA state: cov is {np.shape(state.cov)}, not ({n}, {n})")
    try:
        json.dumps(state.rng_state)
    except (TypeError, ValueError) as exc:
        raise StoreError(f"{phase.value} CMA state: rng_state is not plain JSON ({exc})") from None


def _check_row(row: StateRow, phase: Phase, ind: NewIndividual) -> None:
    where = (
        f"{phase.value} CMA state of individual (run {ind.run_id}, generation "
        f"{ind.generation}, slot {ind.slot})"
    )
    state = ind.start_state if phase is Phase.START else ind.final_state
    if state is not None:
        raise StoreError(f"{where}: give it encoded or as a state, not both")
    if row.phase != phase.value:
        raise StoreError(f"{where}: the encoded row is a {row.phase} state")
    n = ind.n_params
    if row.dim != n:
        raise StoreError(f"{where}: it has dimension {row.dim}, not {n}")
    if row.dtype != VECTOR_DTYPE or any(len(v) != 8 * n for v in (row.mean, row.p_sigma, row.p_c)):
        raise StoreError(f"{where}: its vectors are not {n} {VECTOR_DTYPE} values each")
    size = 0 if row.cov is None else len(row.cov)
    if row.cov_codec not in STORED_CODECS or row.cov_bytes != size:
        raise StoreError(f"{where}: its covariance codec {row.cov_codec!r} or size is not valid")
    try:
        json.dumps(row.rng_state)
    except (TypeError, ValueError) as exc:
        raise StoreError(f"{where}: rng_state is not plain JSON ({exc})") from None


class IndividualsMixin(CovariancesMixin):
    """Adding individuals and reading them back."""

    def add_individual(self, ind: NewIndividual) -> int:
        """Store one finished individual and everything it leaves behind, atomically.

        The individual row, its parent links, start and final CMA states, learning curve and
        best parameters are written in one transaction: on any error nothing is stored.

        Returns:
            The new individual's id.

        Raises:
            StoreError: the slot is taken, a parent is not in the run, the parent roles do not
                fit the origin, or array shapes disagree with ``n_params``.
            RunStateError: the run is done, or another driver took it over.
        """
        self._check_shapes(ind)
        for st, ph in ((ind.start_state, Phase.START), (ind.final_state, Phase.FINAL)):
            if st is not None:
                _check_state(st, ph)
        for encoded, ph in ((ind.start_row, Phase.START), (ind.final_row, Phase.FINAL)):
            if encoded is not None:
                _check_row(encoded, ph, ind)
        # Encode before taking the write lock: rebuilding and compressing a covariance takes a
        # while. What is read meanwhile (the donor's final state) never changes once written.
        states = self._encode_states(ind)
        params = None if ind.best_params is None else encode_vector(ind.best_params)
        with self._write() as s:
            self._writable_run(s, ind.run_id)
            taken = s.scalar(
                select(Individual.id).where(
                    Individual.run_id == ind.run_id,
                    Individual.birth_generation == ind.generation,
                    Individual.slot == ind.slot,
                )
            )
            if taken is not None:
                raise StoreError(
                    f"run {ind.run_id} already has individual {taken} at generation "
                    f"{ind.generation} slot {ind.slot}"
                )
            self._check_parents(s, ind)
            row = Individual(
                run_id=ind.run_id,
                birth_generation=ind.generation,
                slot=ind.slot,
                origin=Origin(ind.origin).value,
                genotype=ind.genotype,
                genotype_hash=ind.genotype_hash,
                n_modules=ind.n_modules,
                n_hinges=ind.n_hinges,
                n_params=ind.n_params,
                viable=bool(ind.viable),
                status=IndividualStatus(ind.status).value,
                reason=ind.reason,
                initial_fitness=_opt_float(ind.initial_fitness),
                fitness=_opt_float(ind.fitness),
                contacts=None if ind.contacts is None else int(ind.contacts),
                height_penalty=_opt_float(ind.height_penalty),
                wall_s=_opt_float(ind.wall_s),
                created_at=self._now_db(),
                worker_id=ind.worker_id,
                **dict(zip(DESCRIPTOR_COLUMNS, ind.descriptors, strict=True)),
            )
            s.add(row)
            s.flush()
            for link in ind.parents:
                s.add(
                    ParentLink(
                        child_id=row.id,
                        parent_id=link.parent_id,
                        role=Role(link.role).value,
                        donor=bool(link.donor),
                        tree_edit_distance=link.tree_edit_distance,
                        descriptor_distance=_opt_float(link.descriptor_distance),
                    )
                )
            for values in states:
                s.add(CmaStateRow(individual_id=row.id, **values))
            if ind.curve is not None:
                s.add_all(
                    LearningCurvePoint(
                        individual_id=row.id, generation=g, best=_opt_float(b), mean=_opt_float(m)
                    )
                    for g, (b, m) in enumerate(zip(ind.curve.best, ind.curve.mean, strict=True))
                )
            if params is not None:
                s.add(
                    BestParams(
                        individual_id=row.id,
                        n_params=ind.n_params,
                        dtype=VECTOR_DTYPE,
                        params=params,
                    )
                )
            s.flush()
            return row.id

    @staticmethod
    def _check_shapes(ind: NewIndividual) -> None:
        where = f"individual (run {ind.run_id}, generation {ind.generation}, slot {ind.slot})"
        if ind.generation < 0 or ind.slot < 0:
            raise StoreError(f"{where}: generation and slot must be non-negative")
        if ind.best_params is not None and np.shape(ind.best_params) != (ind.n_params,):
            raise StoreError(
                f"{where}: best_params has shape {np.shape(ind.best_params)}, "
                f"expected ({ind.n_params},)"
            )
        for name in ("start_state", "final_state"):
            st = getattr(ind, name)
            if st is not None and st.dim != ind.n_params:
                raise StoreError(f"{where}: {name} has dimension {st.dim}, not {ind.n_params}")
        roles = sorted(Role(p.role).value for p in ind.parents)
        expected = sorted(r.value for r in _ROLES[Origin(ind.origin)])
        if roles != expected:
            raise StoreError(
                f"{where}: origin {Origin(ind.origin).value} needs parent roles "
                f"{expected or 'none'}, got {roles or 'none'}"
            )
        if sum(bool(p.donor) for p in ind.parents) > 1:
            raise StoreError(f"{where}: at most one parent can be the donor")
        if ind.parents and not any(p.donor for p in ind.parents):
            raise StoreError(f"{where}: one parent must be marked as the donor")

    def _check_parents(self, s: Session, ind: NewIndividual) -> None:
        for link in ind.parents:
            run = s.scalar(select(Individual.run_id).where(Individual.id == link.parent_id))
            if run != ind.run_id:
                raise StoreError(
                    f"parent {link.parent_id} of individual (run {ind.run_id}, generation "
                    f"{ind.generation}, slot {ind.slot}) is not an individual of run {ind.run_id}"
                )

    # -- reads ---------------------------------------------------------------------------------
    def get_individual(self, individual_id: int) -> IndividualRecord:
        """The individual with this id. Raises StoreError if there is none."""
        with self._read() as s:
            return _individual(self._individual_row(s, individual_id))

    def individuals(self, run_id: int, generation: int | None = None) -> list[IndividualRecord]:
        """A run's individuals (born in ``generation`` if given), by generation then slot.

        A resuming driver calls this with the generation in progress to find the offspring that
        are already stored (their slots).
        """
        stmt = select(Individual).where(Individual.run_id == run_id)
        if generation is not None:
            stmt = stmt.where(Individual.birth_generation == generation)
        stmt = stmt.order_by(Individual.birth_generation, Individual.slot)
        with self._read() as s:
            return [_individual(r) for r in s.scalars(stmt)]

    def parents(self, individual_id: int) -> list[ParentLinkRecord]:
        """The parent links of an individual (none for the initial population), by role."""
        stmt = select(ParentLink).where(ParentLink.child_id == individual_id)
        with self._read() as s:
            return [_link(r) for r in s.scalars(stmt.order_by(ParentLink.role))]

    def children(self, individual_id: int) -> list[ParentLinkRecord]:
        """The links from an individual to its children, by child id."""
        stmt = select(ParentLink).where(ParentLink.parent_id == individual_id)
        with self._read() as s:
            return [_link(r) for r in s.scalars(stmt.order_by(ParentLink.child_id))]

    def donor(self, individual_id: int) -> int | None:
        """The id of the individual's inheritance donor (None for the initial population)."""
        stmt = select(ParentLink.parent_id).where(
            ParentLink.child_id == individual_id, ParentLink.donor.is_(True)
        )
        with self._read() as s:
            return s.scalar(stmt)

    def get_cma_state(
        self, individual_id: int, phase: Phase | str = Phase.FINAL
    ) -> CmaState | None:
        """The CMA state where the individual's learning started or ended (None if none).

        Mean, paths and σ are exact; C is within the codec's tolerance (``cma_state.cov_error``
        holds the error measured when it was written) and exactly symmetric. A start C that was
        not stored is rebuilt: the identity, or the donor's final C mapped (SPEC §6), exactly
        the C the lifetime started from.

        Raises:
            StoreError: the covariance was pruned by the ``covariance`` retention setting (for
                an inherited start: the donor's final covariance was).
        """
        ph = Phase(phase)
        with self._read() as s:
            row = s.get(CmaStateRow, (individual_id, ph.value))
            if row is None:
                self._individual_row(s, individual_id)
                return None
            return self._state(row, self._cov_of(s, row))

    def cma_storage(self, individual_id: int) -> list[CmaStorage]:
        """How the store keeps the individual's CMA states: start first, then final."""
        stmt = (
            select(
                CmaStateRow.phase,
                CmaStateRow.sigma,
                CmaStateRow.generation,
                CmaStateRow.cov_codec,
                CmaStateRow.cov.is_not(None),
                CmaStateRow.cov_bytes,
                CmaStateRow.cov_error,
            )
            .where(CmaStateRow.individual_id == individual_id)
            .order_by(CmaStateRow.phase == Phase.FINAL.value)
        )
        with self._read() as s:
            return [
                CmaStorage(Phase(phase), sigma, gen, codec, bool(stored), size, error)
                for phase, sigma, gen, codec, stored, size, error in s.execute(stmt)
            ]

    def best_individual(
        self, run_id: int, include_nonviable: bool = False
    ) -> IndividualRecord | None:
        """The run's best individual: the learned one of highest locomotion fitness.

        "Best" means one thing everywhere (``inspect best``, the report, docs/queries.md): among
        the individuals that are viable and learned (status ``ok``), the highest locomotion
        fitness, the lowest id of a tie. A non-viable body's recorded 0 is not a fitness it
        reached (it was never simulated), so it is not a best.

        Args:
            run_id: the run.
            include_nonviable: rank every individual with a recorded fitness by that number
                instead, non-viable bodies (fitness 0) included.

        Returns:
            None when no individual of the run qualifies yet.
        """
        stmt = select(Individual).where(
            Individual.run_id == run_id, Individual.fitness.is_not(None)
        )
        if not include_nonviable:
            stmt = stmt.where(Individual.status == IndividualStatus.OK.value)
        stmt = stmt.order_by(Individual.fitness.desc(), Individual.id).limit(1)
        with self._read() as s:
            row = s.scalar(stmt)
            return None if row is None else _individual(row)

    def best_params(self, individual_id: int) -> np.ndarray | None:
        """The best controller parameters (n_params,) float64, exact; None if it never learned."""
        with self._read() as s:
            row = s.get(BestParams, individual_id)
            if row is None:
                self._individual_row(s, individual_id)
                return None
            return decode_vector(row.params, row.n_params, row.dtype)

    def learning_curve(self, individual_id: int) -> LearningCurve | None:
        """Best and mean fitness per CMA generation; None if it never learned."""
        stmt = (
            select(LearningCurvePoint)
            .where(LearningCurvePoint.individual_id == individual_id)
            .order_by(LearningCurvePoint.generation)
        )
        with self._read() as s:
            rows = list(s.scalars(stmt))
            if not rows:
                self._individual_row(s, individual_id)
                return None
            return LearningCurve(
                best=np.array([np.nan if r.best is None else r.best for r in rows]),
                mean=np.array([np.nan if r.mean is None else r.mean for r in rows]),
            )

    def _individual_row(self, s: Session, individual_id: int) -> Individual:
        row = s.get(Individual, individual_id) if 0 <= individual_id <= MAX_INTEGER else None
        if row is None:
            raise NotFoundError(f"no individual with id {individual_id} in {self.label}")
        return row


def _opt_float(x: float | None) -> float | None:
    # SQLite stores NaN as NULL anyway; say so explicitly for every back end.
    if x is None:
        return None
    v = float(x)
    return None if np.isnan(v) else v


def _link(r: ParentLink) -> ParentLinkRecord:
    return ParentLinkRecord(
        child_id=r.child_id,
        parent_id=r.parent_id,
        role=Role(r.role),
        donor=bool(r.donor),
        tree_edit_distance=r.tree_edit_distance,
        descriptor_distance=r.descriptor_distance,
    )


def _individual(r: Individual) -> IndividualRecord:
    created = from_db_time(r.created_at)
    assert created is not None
    return IndividualRecord(
        id=r.id,
        run_id=r.run_id,
        generation=r.birth_generation,
        slot=r.slot,
        origin=Origin(r.origin),
        genotype=r.genotype,
        genotype_hash=r.genotype_hash,
        n_modules=r.n_modules,
        n_hinges=r.n_hinges,
        n_params=r.n_params,
        descriptors=tuple(float(getattr(r, c)) for c in DESCRIPTOR_COLUMNS),
        viable=bool(r.viable),
        status=IndividualStatus(r.status),
        reason=r.reason,
        initial_fitness=r.initial_fitness,
        fitness=r.fitness,
        contacts=r.contacts,
        height_penalty=r.height_penalty,
        wall_s=r.wall_s,
        created_at=created,
    )
