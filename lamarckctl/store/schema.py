"""Where a store lives, how it is opened, and which schema revision it holds.

A target is a SQLite file path, ``:memory:``, or any SQLAlchemy URL. SQLite connections are made
here (not from a URL) so that read-only opens really are read-only (``mode=ro``), a missing file
is never created by accident (``mode=rw``), and every connection gets the same pragmas: WAL,
foreign keys on, a busy timeout. Transactions are begun explicitly (``BEGIN IMMEDIATE`` for
writes) because Python's sqlite3 module would otherwise start them lazily, after the reads.

Read-only opens never leave a file behind and work where nothing may be written (a read-only
mount, a published directory). A store in WAL mode with no ``-wal`` file next to it is at rest:
no writer has it open and the file holds every commit. SQLite would still create ``-wal`` and
``-shm`` files to read it (and fail where it cannot), so such a store is read as ``immutable``.
A ``-wal`` file means a driver is writing (or was killed while it was): the store is then read
through the log with SQLite's locks (``mode=ro``), which sees every commit. The choice is made
for every connection, and a read-only store makes one per read, so a reader that stays open (a
polling ``inspect runs``) follows a driver that starts or stops. An immutable read takes no
lock: should a driver start and fold its log into the file during that one read, the read is
refused (:func:`check_read`) rather than trusted.

A store file created by this lamarckctl uses incremental auto-vacuum (set before its first page
is written; ``lamarckctl db vacuum`` converts an older file), so space freed by pruning
covariances can be handed back to the file system (:mod:`lamarckctl.store.space`); the
write-ahead log is truncated to :data:`WAL_LIMIT_BYTES` after a checkpoint.

Migrations are alembic scripts shipped as the package ``lamarckctl.migrations`` (the top-level
``migrations/`` directory of the source tree); they run programmatically, no ``alembic.ini``.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any
from urllib.parse import quote

from sqlalchemy import Connection, Engine, create_engine, event, inspect, make_url, text
from sqlalchemy.exc import IntegrityError, StatementError
from sqlalchemy.pool import NullPool, QueuePool, StaticPool

from lamarckctl.errors import StoreError
from lamarckctl.store.revision_chain import (
    VERSION_TABLE,
    check_revision,
    head_revision,
    migrations_dir,
    revisions,
)
from lamarckctl.store.sqlitefile import (
    BUSY_TIMEOUT_S,
    changed_since_opened,
    connect_readonly,
    describe_sqlite_error,
    read_at_rest,
    wal_path,
)

if TYPE_CHECKING:
    from alembic.config import Config

__all__ = [
    "VERSION_TABLE",
    "Target",
    "resolve",
    "make_engine",
    "migrations_dir",
    "revisions",
    "head_revision",
    "alembic_config",
    "read_revision",
    "check_revision",
    "describe_error",
    "raw_sqlite",
    "check_read",
    "read_at_rest",
    "wal_path",
]

#: The write-ahead log is cut back to this size after a checkpoint (SQLite keeps it otherwise).
WAL_LIMIT_BYTES = 64 * 1024 * 1024


@dataclass(frozen=True)
class Target:
    """A resolved store location: a SQLite file, in-memory SQLite, or another database URL."""

    path: Path | None = None
    memory: bool = False
    url: str | None = None

    @property
    def label(self) -> str:
        """How messages name the store (never a password)."""
        if self.path is not None:
            return str(self.path)
        if self.memory:
            return ":memory:"
        return make_url(self.url or "").render_as_string(hide_password=True)

    @property
    def is_sqlite(self) -> bool:
        return self.path is not None or self.memory


def resolve(url_or_path: str | Path) -> Target:
    """Turn a path, ``:memory:`` or a SQLAlchemy URL into a :class:`Target`."""
    s = str(url_or_path)
    if s in (":memory:", "sqlite://", "sqlite:///:memory:"):
        return Target(memory=True)
    if "://" in s:
        url = make_url(s)
        if url.get_backend_name() == "sqlite":
            if not url.database or url.database == ":memory:":
                return Target(memory=True)
            return Target(path=Path(url.database))
        return Target(url=s)
    return Target(path=Path(s))


def make_engine(target: Target, *, readonly: bool, create: bool = False) -> Engine:
    """An engine for ``target``; for SQLite files, ``create`` allows making a new file."""
    if not target.is_sqlite:
        return create_engine(target.url or "", future=True)
    if target.memory:

        def connect() -> sqlite3.Connection:
            return sqlite3.connect(":memory:", check_same_thread=False, isolation_level=None)

        # One connection for the engine's life: an in-memory database dies with its connection.
        engine = create_engine("sqlite://", creator=connect, poolclass=StaticPool)
    elif readonly:
        assert target.path is not None
        path = target.path

        def connect() -> sqlite3.Connection:
            # Decided per connection: a driver may start (or stop) writing while a reader
            # such as a polling `inspect runs` keeps the store open.
            return connect_readonly(path)

        # A fresh connection for every read, so each one decides how to read (cheap in SQLite).
        engine = create_engine("sqlite://", creator=connect, poolclass=NullPool)
    else:
        assert target.path is not None
        mode = "rwc" if create else "rw"
        uri = f"file:{quote(str(target.path.resolve()))}?mode={mode}"

        def connect() -> sqlite3.Connection:
            return sqlite3.connect(
                uri, uri=True, timeout=BUSY_TIMEOUT_S, check_same_thread=False, isolation_level=None
            )

        engine = create_engine("sqlite://", creator=connect, poolclass=QueuePool)
    wal = target.path is not None and not readonly
    query_only = target.path is not None and readonly

    @event.listens_for(engine, "connect")
    def _pragmas(dbapi_con: sqlite3.Connection, _record: Any) -> None:
        dbapi_con.execute(f"PRAGMA busy_timeout = {int(BUSY_TIMEOUT_S * 1000)}")
        dbapi_con.execute("PRAGMA foreign_keys = ON")
        if wal:
            # A new file (no page yet) gets incremental auto-vacuum, before WAL writes its
            # header. Only then: on an existing file the pragma would write to it.
            if dbapi_con.execute("PRAGMA page_count").fetchone()[0] == 0:
                dbapi_con.execute("PRAGMA auto_vacuum = INCREMENTAL")
            dbapi_con.execute("PRAGMA journal_mode = WAL")
            dbapi_con.execute("PRAGMA synchronous = NORMAL")
            dbapi_con.execute(f"PRAGMA journal_size_limit = {WAL_LIMIT_BYTES}")
        if query_only:
            dbapi_con.execute("PRAGMA query_only = ON")

    @event.listens_for(engine, "begin")
    def _begin(conn: Connection) -> None:
        # Writers take the write lock up front, so a read-then-write transaction never fails
        # half-way with SQLITE_BUSY when another process wrote in between.
        write = conn.get_execution_options().get("lamarckctl_write", False)
        conn.exec_driver_sql("BEGIN IMMEDIATE" if write else "BEGIN")

    return engine


def check_read(conn: Connection, label: str) -> None:
    """Refuse what a read found if its store changed under it (call when the read is done).

    A connection that read a store at rest as immutable took no lock; should a driver have
    started writing meanwhile and folded its log into the file, the rows read may be torn.

    Raises:
        StoreError: the file changed while the connection read it.
    """
    raw = conn.connection.driver_connection
    if isinstance(raw, sqlite3.Connection) and changed_since_opened(raw):
        raise StoreError(
            f"{label} changed while it was being read (a driver started writing to it); "
            "run the command again"
        )


def raw_sqlite(conn: Connection) -> sqlite3.Connection:
    """The sqlite3 connection under a SQLAlchemy connection."""
    raw = conn.connection.driver_connection
    assert isinstance(raw, sqlite3.Connection)
    return raw


# -- migrations ----------------------------------------------------------------------------------
def alembic_config(connection: Connection | None = None) -> Config:
    """An alembic Config pointing at the shipped scripts, optionally bound to ``connection``."""
    from alembic.config import Config

    cfg = Config()
    cfg.set_main_option("script_location", str(migrations_dir()))
    cfg.attributes["connection"] = connection
    cfg.attributes["version_table"] = VERSION_TABLE
    return cfg


def read_revision(conn: Connection, label: str = "the database") -> str | None:
    """The store's revision; None for an empty database.

    Raises:
        StoreError: the database has tables but is not a lamarckctl store.
    """
    tables = set(inspect(conn).get_table_names())
    if VERSION_TABLE not in tables:
        if tables:
            raise StoreError(
                f"{label} is not a lamarckctl store: it has tables ({', '.join(sorted(tables)[:3])}"
                f"{', ...' if len(tables) > 3 else ''}) but no {VERSION_TABLE} table"
            )
        return None
    rows = conn.execute(text(f"SELECT version_num FROM {VERSION_TABLE}")).fetchall()
    if len(rows) != 1:
        raise StoreError(f"{label} is damaged: {VERSION_TABLE} holds {len(rows)} rows, expected 1")
    return str(rows[0][0])


def describe_error(exc: BaseException, label: str) -> StoreError:
    """A one-line :class:`StoreError` for a database error met while opening ``label``."""
    orig = exc.orig if isinstance(exc, StatementError) and exc.orig is not None else exc
    msg = str(orig).splitlines()[0] if str(orig) else type(orig).__name__
    if isinstance(exc, IntegrityError) or "constraint failed" in msg.lower():
        return StoreError(f"{label} refused the write ({msg}); nothing was stored")
    return describe_sqlite_error(msg, label) or StoreError(f"cannot use store {label}: {msg}")


@contextmanager
def guarded(label: str) -> Iterator[None]:
    """Turn database errors raised inside the block into one-line :class:`StoreError`."""
    try:
        yield
    except (StatementError, sqlite3.DatabaseError) as exc:
        raise describe_error(exc, label) from None
