"""Generation boundaries, populations, the novelty archive, lineage, retention and plain SQL.

A generation boundary is one transaction: the members of P_g with their scores, the archive
entries added in g, and the run's ``current_generation``. A resumed run starts after the last
boundary committed; offspring stored after it are found with ``individuals(run, generation)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from sqlalchemy import and_, exists, select, text, update
from sqlalchemy.orm import Session, aliased

from lamarckctl.errors import ConfigError, RunStateError, StoreError
from lamarckctl.store.base import StoreBase
from lamarckctl.store.codecs import INHERITED_CODEC, LOWRANK_CODEC
from lamarckctl.store.models import Archive, CmaStateRow, Individual, ParentLink, Population
from lamarckctl.store.readonly import run_sqlite_query
from lamarckctl.store.records import (
    DESCRIPTOR_COLUMNS,
    ArchiveEntry,
    CovariancePolicy,
    GenerationStats,
    LineageEntry,
    Membership,
    Phase,
    PopulationEntry,
    QueryResult,
)
from lamarckctl.store.schema import check_read, guarded, raw_sqlite
from lamarckctl.store.space import StoreSpace, reclaim, space_of

__all__ = ["GenerationsMixin"]

# Ancestors of one individual: the lineage view seeded at one child, so only its family is
# walked (the view itself walks every individual of the store).
_LINEAGE_OF = text(
    """
    WITH RECURSIVE walk(ancestor, depth) AS (
        SELECT parent_id, 1 FROM parent_link WHERE child_id = :child
        UNION
        SELECT parent_link.parent_id, walk.depth + 1
        FROM walk JOIN parent_link ON parent_link.child_id = walk.ancestor
    )
    SELECT ancestor, MIN(depth) AS depth FROM walk GROUP BY ancestor ORDER BY depth, ancestor
    """
)


def _kept_for(run_id: int, generation: int) -> Any:
    """The members of P_g, and every donor a member's factored final is rebuilt from (a CTE).

    A ``lowrank-f32`` final with an ``inherited`` start needs its donor's final; that one may
    need its own donor's, and so on.
    """
    start = aliased(CmaStateRow)
    final = aliased(CmaStateRow)
    members = select(Population.individual_id.label("id")).where(
        Population.run_id == run_id, Population.generation == generation
    )
    kept = members.cte("kept", recursive=True)
    donors = (
        select(ParentLink.parent_id.label("id"))
        .join(kept, ParentLink.child_id == kept.c.id)
        .join(final, and_(final.individual_id == kept.c.id, final.phase == Phase.FINAL.value))
        .join(start, and_(start.individual_id == kept.c.id, start.phase == Phase.START.value))
        .where(
            ParentLink.donor.is_(True),
            final.cov_codec == LOWRANK_CODEC,
            start.cov_codec == INHERITED_CODEC,
        )
    )
    return kept.union(donors)


class GenerationsMixin(StoreBase):
    """Generation boundaries and the reads that span individuals."""

    def commit_generation(
        self,
        run_id: int,
        generation: int,
        population: Sequence[PopulationEntry],
        archive: Sequence[int] = (),
    ) -> None:
        """Commit the boundary of ``generation`` atomically.

        Args:
            run_id: the run.
            generation: the generation whose population P_g this is; must follow the last one
                committed (0 first).
            population: the members of P_g with rank (0 = best) and, with novelty, their
                novelty and combined fitness at this generation.
            archive: ids of the individuals that enter the novelty archive in this generation.

        Raises:
            RunStateError: the generation is not the next one, or the run is done.
            StoreError: an empty population, repeated members or ranks, or a member or
                archive entry that is not an individual of the run born by this generation.
        """
        ids = [e.individual_id for e in population]
        if not ids:
            raise StoreError(f"run {run_id} generation {generation}: the population is empty")
        if len(set(ids)) != len(ids):
            raise StoreError(f"run {run_id} generation {generation}: a member appears twice")
        if len({e.rank for e in population}) != len(ids):
            raise StoreError(f"run {run_id} generation {generation}: two members share a rank")
        with self._write() as s:
            run = self._writable_run(s, run_id)
            expected = 0 if run.current_generation is None else run.current_generation + 1
            if generation != expected:
                raise RunStateError(
                    f"run {run_id}: cannot commit generation {generation}, the next one to "
                    f"commit is {expected}"
                )
            self._check_members(s, run_id, generation, set(ids) | set(archive))
            s.add_all(
                Population(
                    run_id=run_id,
                    generation=generation,
                    individual_id=e.individual_id,
                    rank=int(e.rank),
                    novelty=None if e.novelty is None else float(e.novelty),
                    combined_fitness=None
                    if e.combined_fitness is None
                    else float(e.combined_fitness),
                )
                for e in population
            )
            if archive:
                present = set(
                    s.scalars(
                        select(Archive.individual_id).where(
                            Archive.run_id == run_id, Archive.individual_id.in_(list(archive))
                        )
                    )
                )
                if present or len(set(archive)) != len(archive):
                    raise StoreError(
                        f"run {run_id} generation {generation}: individuals "
                        f"{sorted(present) or 'given twice'} are already in the archive"
                    )
                s.add_all(
                    Archive(run_id=run_id, individual_id=i, generation=generation) for i in archive
                )
            run.current_generation = generation

    def _check_members(self, s: Session, run_id: int, generation: int, ids: set[int]) -> None:
        found = set(
            s.scalars(
                select(Individual.id).where(
                    Individual.id.in_(list(ids)),
                    Individual.run_id == run_id,
                    Individual.birth_generation <= generation,
                )
            )
        )
        missing = sorted(ids - found)
        if missing:
            raise StoreError(
                f"run {run_id} generation {generation}: {missing[:5]} are not individuals of "
                f"the run born by generation {generation}"
            )

    def last_complete_generation(self, run_id: int) -> int | None:
        """The last generation whose boundary was committed (None: not even P_0)."""
        with self._read() as s:
            return self._run_row(s, run_id).current_generation

    def population(self, run_id: int, generation: int | None = None) -> list[PopulationEntry]:
        """The members of P_g (the last committed generation if None), best rank first."""
        with self._read() as s:
            if generation is None:
                generation = self._run_row(s, run_id).current_generation
                if generation is None:
                    return []
            stmt = (
                select(Population)
                .where(Population.run_id == run_id, Population.generation == generation)
                .order_by(Population.rank)
            )
            return [
                PopulationEntry(r.individual_id, r.rank, r.novelty, r.combined_fitness)
                for r in s.scalars(stmt)
            ]

    def memberships(self, individual_id: int) -> list[Membership]:
        """Every generation whose P_g held the individual, oldest first (none: never selected)."""
        stmt = (
            select(Population)
            .where(Population.individual_id == individual_id)
            .order_by(Population.generation)
        )
        with self._read() as s:
            return [
                Membership(r.generation, r.rank, r.novelty, r.combined_fitness)
                for r in s.scalars(stmt)
            ]

    def archive(self, run_id: int) -> list[ArchiveEntry]:
        """The run's novelty archive in the order it grew, with each entry's descriptors."""
        cols = [getattr(Individual, c) for c in DESCRIPTOR_COLUMNS]
        stmt = (
            select(Archive.individual_id, Archive.generation, *cols)
            .join(Individual, Individual.id == Archive.individual_id)
            .where(Archive.run_id == run_id)
            .order_by(Archive.generation, Archive.individual_id)
        )
        with self._read() as s:
            rows = s.execute(stmt)
            return [ArchiveEntry(r[0], r[1], tuple(float(v) for v in r[2:])) for r in rows]

    def generation_stats(self, run_id: int) -> list[GenerationStats]:
        """Rows of the ``generation_stats`` view for one run, by generation."""
        stmt = text(
            "SELECT run_id, generation, size, mean_fitness, max_fitness, mean_parent_distance "
            "FROM generation_stats WHERE run_id = :run ORDER BY generation"
        )
        with self._read() as s:
            return [GenerationStats(*r) for r in s.execute(stmt, {"run": run_id})]

    def lineage(self, individual_id: int) -> list[LineageEntry]:
        """Every ancestor of an individual at its shortest depth, nearest first."""
        with self._read() as s:
            return [LineageEntry(a, d) for a, d in s.execute(_LINEAGE_OF, {"child": individual_id})]

    # -- retention -----------------------------------------------------------------------------
    def prune_covariances(self, run_id: int, policy: CovariancePolicy | str) -> int:
        """Drop the covariance matrices that the retention ``policy`` does not keep.

        Called by the driver after each generation boundary. Only individuals born by the last
        committed generation and not in its population are touched, so no possible future donor
        (and no offspring of the generation in progress) ever loses its state. A kept final
        covariance stored as its lifetime's change (``lowrank-f32``) is rebuilt from its start,
        so from its donor's final: those donors keep theirs too, down the chain. Means, σ and
        paths are kept. Freed pages go back to the file system (incremental auto-vacuum).

        Returns:
            How many CMA states lost their covariance.
        """
        try:
            pol = CovariancePolicy(policy)
        except ValueError:
            raise ConfigError(f"covariance must be all, parents or none, got {policy!r}") from None
        if pol is CovariancePolicy.ALL:
            return 0
        with self._write() as s:
            current = self._run_row(s, run_id).current_generation
            if current is None:
                return 0
            kept = _kept_for(run_id, current)
            gone = select(Individual.id).where(
                Individual.run_id == run_id,
                Individual.birth_generation <= current,
                Individual.id.not_in(select(kept.c.id)),
            )
            if pol is CovariancePolicy.PARENTS:
                was_donor = exists().where(
                    and_(ParentLink.parent_id == Individual.id, ParentLink.donor.is_(True))
                )
                gone = gone.where(~was_donor)
            result = s.execute(
                update(CmaStateRow)
                .where(CmaStateRow.individual_id.in_(gone), CmaStateRow.cov.is_not(None))
                .values(cov=None)
            )
            return int(getattr(result, "rowcount", 0) or 0)

    # -- file space ----------------------------------------------------------------------------
    def space(self) -> StoreSpace | None:
        """The store file's size, log and free pages; None for a store that is not a file."""
        if self._target.path is None:
            return None
        with guarded(self.label), self._engine.connect() as conn:
            return space_of(raw_sqlite(conn), self._target.path)

    def reclaim_space(self) -> int:
        """Hand the file's free pages back to the file system; how many pages were freed.

        The driver calls it after every pruning. It needs incremental auto-vacuum, which every
        store created by this lamarckctl has (``lamarckctl db vacuum`` converts an older one);
        elsewhere it does nothing.
        """
        if self._target.path is None or self._readonly:
            return 0
        with guarded(self.label), self._engine.connect() as conn:
            return reclaim(raw_sqlite(conn))

    # -- plain SQL -----------------------------------------------------------------------------
    def query(
        self, sql: str, params: Mapping[str, Any] | Sequence[Any] | None = None
    ) -> QueryResult:
        """Run one read-only SQL statement; a statement that would write is refused.

        Args:
            sql: one statement, with ``:name`` placeholders for ``params``.
            params: values bound by the database driver (never formatted into the SQL).

        Raises:
            StoreError: the statement would write, is not one statement, or fails.
        """
        if not self._target.is_sqlite:
            return self._query_generic(sql, params)
        with guarded(self.label), self._engine.connect() as conn:
            result = run_sqlite_query(
                raw_sqlite(conn), sql, params, readonly_connection=self._readonly
            )
            check_read(conn, self.label)
            return result

    def _query_generic(
        self, sql: str, params: Mapping[str, Any] | Sequence[Any] | None
    ) -> QueryResult:
        # Other back ends: a read-only transaction that is always rolled back.
        with guarded(self.label), self._engine.connect() as conn, conn.begin() as tx:
            conn.exec_driver_sql("SET TRANSACTION READ ONLY")
            try:
                result = conn.execute(text(sql), dict(params or {}))
                columns = tuple(result.keys()) if result.returns_rows else ()
                rows = tuple(tuple(r) for r in result) if result.returns_rows else ()
            finally:
                tx.rollback()
        return QueryResult(columns=columns, rows=rows)
