"""The store's record of arithmetic: which fingerprint each run, driver and worker computed with.

A run's lifetimes reproduce bit for bit only on the arithmetic they were computed with
(:mod:`lamarckctl.arithmetic`). The store keeps every fingerprint seen (``fingerprint``), the
run's own (``run.fingerprint``, set when a driver first holds the run), every driver session and
worker that took part (``worker``), which worker learned each individual
(``individual.worker_id``), and whether another arithmetic was let in on purpose
(``run.arithmetic_mixed``). The driver decides what is allowed; this mixin only records.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from lamarckctl.store.base import StoreBase, from_db_time
from lamarckctl.store.models import FingerprintRow, Individual, Run, Worker

__all__ = ["ArithmeticMixin", "RunArithmetic", "WorkerRecord"]


@dataclass(frozen=True)
class WorkerRecord:
    """A driver session or worker that took part in a run.

    Attributes:
        id: primary key (``individual.worker_id``).
        fingerprint: its arithmetic's key; ``summary``: that arithmetic in one line.
        host: the machine it ran on.
        kind: ``driver`` or ``worker``.
        first_at: when it first took part (UTC).
        lifetimes: individuals it learned.
    """

    id: int
    fingerprint: str
    summary: str
    host: str
    kind: str
    first_at: datetime
    lifetimes: int


@dataclass(frozen=True)
class RunArithmetic:
    """A run's arithmetic as the store has it.

    Attributes:
        run_id: the run.
        fingerprint: its arithmetic's key; None for a run no driver of revision 0006 or later
            has held yet (or one stored before it: its arithmetic is unknown).
        summary: that arithmetic in one line ('' when unknown).
        mixed: a driver or worker of another arithmetic was let in on purpose.
        workers: every driver session and worker recorded, in order of appearance.
        unrecorded: individuals learned with no worker on record (stored before 0006).
    """

    run_id: int
    fingerprint: str | None
    summary: str
    mixed: bool
    workers: tuple[WorkerRecord, ...]
    unrecorded: int

    @property
    def fingerprints(self) -> tuple[str, ...]:
        """Every arithmetic that took part, the run's own first."""
        seen = [self.fingerprint] if self.fingerprint else []
        for w in self.workers:
            if w.fingerprint not in seen:
                seen.append(w.fingerprint)
        return tuple(seen)


class ArithmeticMixin(StoreBase):
    """Fingerprints of runs, drivers and workers (mixed into :class:`~lamarckctl.store.Store`)."""

    def _fingerprint_row(self, s: Session, key: str, summary: str, payload: dict[str, Any]) -> None:
        if s.get(FingerprintRow, key) is None:
            s.add(
                FingerprintRow(key=key, summary=summary, payload=payload, created_at=self._now_db())
            )
            s.flush()

    def _worker_row(self, s: Session, run_id: int, key: str, host: str, kind: str) -> Worker:
        row = s.scalar(
            select(Worker).where(
                Worker.run_id == run_id,
                Worker.fingerprint == key,
                Worker.host == host,
                Worker.kind == kind,
            )
        )
        if row is None:
            row = Worker(
                run_id=run_id, fingerprint=key, host=host, kind=kind, first_at=self._now_db()
            )
            s.add(row)
            s.flush()
        return row

    def record_driver_arithmetic(
        self,
        run_id: int,
        key: str,
        summary: str,
        payload: dict[str, Any],
        host: str,
        *,
        mixed: bool = False,
    ) -> RunArithmetic:
        """Record a driver session on a run this Store holds; the run takes ``key`` if it has none.

        Args:
            mixed: the session's arithmetic differs from the run's and was allowed: the run is
                marked ``arithmetic_mixed`` from now on.

        Raises:
            RunStateError: this Store does not hold the run.
        """
        with self._write() as s:
            run = self._check_claim(s, run_id)
            self._fingerprint_row(s, key, summary, payload)
            if run.fingerprint is None:
                run.fingerprint = key
            if mixed:
                run.arithmetic_mixed = True
            self._worker_row(s, run_id, key, host, "driver")
        return self.run_arithmetic(run_id)

    def worker_for(
        self, run_id: int, key: str, summary: str, payload: dict[str, Any], host: str
    ) -> int:
        """The id of the worker row (run, arithmetic, host), made if new; for ``worker_id``."""
        with self._write() as s:
            self._run_row(s, run_id)
            self._fingerprint_row(s, key, summary, payload)
            return int(self._worker_row(s, run_id, key, host, "worker").id)

    def mark_arithmetic_mixed(self, run_id: int) -> None:
        """Record that a worker of another arithmetic was let in (``arithmetic_mixed``)."""
        with self._write() as s:
            self._run_row(s, run_id).arithmetic_mixed = True

    def run_arithmetic(self, run_id: int) -> RunArithmetic:
        """The run's arithmetic, its drivers and workers (and their lifetimes)."""
        with self._read() as s:
            run: Run = self._run_row(s, run_id)
            counts = dict(
                s.execute(
                    select(Individual.worker_id, func.count())
                    .where(Individual.run_id == run_id, Individual.worker_id.is_not(None))
                    .group_by(Individual.worker_id)
                ).all()
            )
            unrecorded = s.scalar(
                select(func.count()).where(
                    Individual.run_id == run_id,
                    Individual.worker_id.is_(None),
                    Individual.status != "nonviable",
                )
            )
            summaries = dict(s.execute(select(FingerprintRow.key, FingerprintRow.summary)).all())
            workers = tuple(
                WorkerRecord(
                    id=w.id,
                    fingerprint=w.fingerprint,
                    summary=summaries.get(w.fingerprint, w.fingerprint),
                    host=w.host,
                    kind=w.kind,
                    first_at=from_db_time(w.first_at) or w.first_at,
                    lifetimes=int(counts.get(w.id, 0)),
                )
                for w in s.scalars(
                    select(Worker).where(Worker.run_id == run_id).order_by(Worker.id)
                )
            )
            return RunArithmetic(
                run_id=run_id,
                fingerprint=run.fingerprint,
                summary=summaries.get(run.fingerprint, "") if run.fingerprint else "",
                mixed=bool(run.arithmetic_mixed),
                workers=workers,
                unrecorded=int(unrecorded or 0),
            )

    def fingerprint_payload(self, key: str) -> dict[str, Any] | None:
        """The whole fingerprint stored under ``key``, or None."""
        with self._read() as s:
            row = s.get(FingerprintRow, key)
            return None if row is None else dict(row.payload)
