"""One read-only SQL statement on a store file, with nothing but Python's sqlite3.

``lamarckctl query`` runs here rather than through :class:`~lamarckctl.store.api.Store`, whose
SQLAlchemy and numpy take most of a second to import: a query that polls a running store starts
in a fraction of one. The store is opened and checked by the same rules as ``Store.open(path,
readonly=True)`` followed by ``Store.query`` (the same connection of :mod:`.sqlitefile`, the
same revision check of :mod:`.revision_chain`, the same guarded statement of :mod:`.readonly`,
the same messages); ``tests/store/test_store_readonly.py`` holds the two to the same answers.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from lamarckctl.errors import NotFoundError, StoreError
from lamarckctl.store.readonly import QueryResult, run_sqlite_query
from lamarckctl.store.revision_chain import check_revision, read_sqlite_revision
from lamarckctl.store.sqlitefile import (
    BUSY_TIMEOUT_S,
    changed_since_opened,
    connect_readonly,
    describe_sqlite_error,
)

__all__ = ["query_file", "is_store_file", "open_checked", "connect", "describe"]


def is_store_file(target: str | Path) -> bool:
    """Whether ``target`` names a SQLite file (not ``:memory:``, not a database URL)."""
    text = str(target)
    return "://" not in text and text != ":memory:"


def query_file(
    path: Path, sql: str, params: Mapping[str, Any] | Sequence[Any] | None = None
) -> QueryResult:
    """Run one read-only statement on the store file at ``path``.

    Raises:
        NotFoundError: no file at ``path``.
        StoreError: not a store, a store of another revision (``SchemaVersionError``), or
            SQLite failed reading it.
        QueryError: the statement would write, is not one statement, or is wrong.
    """
    label = str(path)
    con = open_checked(path)
    try:
        result = run_sqlite_query(con, sql, params, readonly_connection=True)
        if changed_since_opened(con):
            raise StoreError(
                f"{label} changed while it was being read (a driver started writing to it); "
                "run the command again"
            )
        return result
    finally:
        con.close()


def open_checked(path: Path) -> sqlite3.Connection:
    """The store file at ``path``, open read-only, its revision checked (this lamarckctl's).

    Raises:
        NotFoundError: no file at ``path``.
        StoreError: a directory, not a store, a store of another revision, or SQLite failed.
    """
    label = str(path)
    if path.is_dir():
        raise StoreError(f"{label} is a directory, not a store file")
    if not path.exists():
        raise NotFoundError(f"no store at {label}; create one with `lamarckctl db upgrade {label}`")
    con = connect(path)
    try:
        check_revision(read_sqlite_revision(con, label), label)
    except sqlite3.Error as exc:
        con.close()
        raise describe(exc, label) from None
    except BaseException:
        con.close()
        raise
    return con


def connect(path: Path) -> sqlite3.Connection:
    """A read-only connection to the store file at ``path`` with the pragmas of every read
    (the revision unchecked: :func:`open_checked` checks it).

    Raises:
        StoreError: SQLite cannot open it (said in one line).
    """
    try:
        con = connect_readonly(path)
    except sqlite3.Error as exc:
        raise describe(exc, str(path)) from None
    try:
        con.execute(f"PRAGMA busy_timeout = {int(BUSY_TIMEOUT_S * 1000)}")
        con.execute("PRAGMA foreign_keys = ON")
        con.execute("PRAGMA query_only = ON")
    except sqlite3.Error as exc:
        con.close()
        raise describe(exc, str(path)) from None
    return con


def describe(exc: sqlite3.Error, label: str) -> StoreError:
    """What SQLite said reading ``label``, as one line."""
    msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return describe_sqlite_error(msg, label) or StoreError(f"cannot use store {label}: {msg}")
