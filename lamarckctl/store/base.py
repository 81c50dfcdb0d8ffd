"""What every part of the ``Store`` shares: its engine, its transactions, and run lookups.

:class:`StoreBase` is not used on its own; :class:`lamarckctl.store.api.Store` combines it with
the experiment/run methods and the mixins for individuals and generations.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import UTC, datetime

from sqlalchemy import Engine
from sqlalchemy.orm import Session

from lamarckctl.errors import RunStateError, StoreError
from lamarckctl.store.models import Run
from lamarckctl.store.records import MAX_INTEGER, RunStatus
from lamarckctl.store.runrecords import run_not_found
from lamarckctl.store.schema import Target, check_read, guarded

__all__ = ["Clock", "StoreBase", "to_db_time", "from_db_time", "utc_now"]

Clock = Callable[[], datetime]


def utc_now() -> datetime:
    """The current time, UTC."""
    return datetime.now(UTC)


def to_db_time(dt: datetime) -> datetime:
    """Times are stored as naive UTC (portable across back ends)."""
    return dt.astimezone(UTC).replace(tzinfo=None) if dt.tzinfo else dt


def from_db_time(dt: datetime | None) -> datetime | None:
    """A stored time as an aware UTC datetime."""
    return None if dt is None else dt.replace(tzinfo=UTC)


class StoreBase:
    """The engine, the transaction helpers and the driver claims of one open store."""

    def __init__(self, engine: Engine, target: Target, *, readonly: bool, clock: Clock) -> None:
        self._engine = engine
        self._target = target
        self._readonly = readonly
        self._clock = clock
        # run id -> the covariance codec of its experiment (an experiment's config never changes).
        self._codecs: dict[int, str] = {}
        # run id -> (host, pid) of the claims this Store holds (see Store.claim_run).
        self._claims: dict[int, tuple[str, int]] = {}

    def close(self) -> None:
        """Release the connections (for SQLite, this folds the write-ahead log into the file)."""
        self._engine.dispose()

    def __enter__(self) -> StoreBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def label(self) -> str:
        """The store's path or URL, as messages name it."""
        return self._target.label

    @property
    def readonly(self) -> bool:
        """Whether every write refuses."""
        return self._readonly

    # -- transactions ----------------------------------------------------------------------------
    @contextmanager
    def _read(self) -> Iterator[Session]:
        """A session in one read transaction (a consistent snapshot)."""
        with guarded(self.label), self._engine.connect() as conn, Session(bind=conn) as session:
            yield session
            check_read(conn, self.label)

    @contextmanager
    def _write(self) -> Iterator[Session]:
        """A session in one write transaction: committed at the end, rolled back on error."""
        if self._readonly:
            raise StoreError(f"store {self.label} is open read-only; it cannot be changed")
        with guarded(self.label), self._engine.connect() as conn:
            conn.execution_options(lamarckctl_write=True)
            with conn.begin(), Session(bind=conn, autoflush=False) as session:
                yield session
                session.flush()

    def _now_db(self) -> datetime:
        return to_db_time(self._clock())

    # -- runs --------------------------------------------------------------------------------------
    def _run_row(self, s: Session, run_id: int) -> Run:
        row = s.get(Run, run_id) if 0 <= run_id <= MAX_INTEGER else None
        if row is None:
            raise run_not_found(run_id, self.label)
        return row

    def _check_claim(self, s: Session, run_id: int) -> Run:
        claim = self._claims.get(run_id)
        if claim is None:
            raise RunStateError(
                f"run {run_id} was not claimed by this driver; call claim_run first"
            )
        row = self._run_row(s, run_id)
        if row.status != RunStatus.RUNNING.value or (row.driver_host, row.driver_pid) != claim:
            raise RunStateError(
                f"run {run_id} is no longer held by this driver (status {row.status}, driver "
                f"{row.driver_host} pid {row.driver_pid}); stop writing to it"
            )
        return row

    def _writable_run(self, s: Session, run_id: int) -> Run:
        """The run, refusing writes to a finished run or to one another driver took over."""
        row = self._run_row(s, run_id)
        if row.status == RunStatus.DONE.value:
            raise RunStateError(f"run {run_id} is done; it takes no more writes")
        if run_id in self._claims:
            self._check_claim(s, run_id)
        return row
