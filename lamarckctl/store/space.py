"""The store file's size: how much of it is data, how much free pages, and giving them back.

SQLite never shrinks a file on its own: pages freed by pruning covariances stay in the file, on
its free list, for later writes. A store created by this lamarckctl uses incremental auto-vacuum,
so :func:`reclaim` (called by :meth:`Store.reclaim_space` after every pruning) moves the last
pages of the file into the holes and truncates it. A store created before that can be converted
once with :func:`vacuum_store` (``lamarckctl db vacuum``), which rewrites the whole file.
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from pathlib import Path

from lamarckctl.errors import StoreError
from lamarckctl.store.schema import (
    BUSY_TIMEOUT_S,
    WAL_LIMIT_BYTES,
    check_revision,
    describe_error,
    guarded,
    make_engine,
    raw_sqlite,
    resolve,
    revisions,
)

__all__ = ["StoreSpace", "space_of", "store_space", "reclaim", "vacuum_store", "VacuumResult"]

_AUTO_VACUUM = {0: "none", 1: "full", 2: "incremental"}


@dataclass(frozen=True)
class StoreSpace:
    """Where a store file's bytes go.

    Attributes:
        file_bytes: the main file's size.
        wal_bytes: the write-ahead log's size (0 when there is none).
        page_size: bytes per page.
        free_pages: pages on the free list (in the file, holding nothing).
        auto_vacuum: ``none``, ``full`` or ``incremental``.
    """

    file_bytes: int
    wal_bytes: int
    page_size: int
    free_pages: int
    auto_vacuum: str

    @property
    def free_bytes(self) -> int:
        return self.free_pages * self.page_size

    @property
    def total_bytes(self) -> int:
        """What the store takes on disk: the file and its log."""
        return self.file_bytes + self.wal_bytes


def space_of(con: sqlite3.Connection, path: Path) -> StoreSpace:
    """The :class:`StoreSpace` of the store at ``path``, read through ``con``."""
    page_size = int(con.execute("PRAGMA page_size").fetchone()[0])
    free = int(con.execute("PRAGMA freelist_count").fetchone()[0])
    mode = _AUTO_VACUUM.get(int(con.execute("PRAGMA auto_vacuum").fetchone()[0]), "unknown")
    wal = path.with_name(path.name + "-wal")
    return StoreSpace(
        file_bytes=path.stat().st_size,
        wal_bytes=wal.stat().st_size if wal.exists() else 0,
        page_size=page_size,
        free_pages=free,
        auto_vacuum=mode,
    )


def store_space(url_or_path: str | Path) -> StoreSpace | None:
    """The :class:`StoreSpace` of a store file, read-only; None for a store that is no file."""
    target = resolve(url_or_path)
    if target.path is None:
        return None
    engine = make_engine(target, readonly=True)
    try:
        with guarded(target.label), engine.connect() as conn:
            return space_of(raw_sqlite(conn), target.path)
    finally:
        engine.dispose()


def reclaim(con: sqlite3.Connection) -> int:
    """Give the free pages back to the file system (incremental auto-vacuum); pages freed.

    Does nothing on a file without incremental auto-vacuum. A passive checkpoint then folds the
    moved pages into the main file, which is where the file shrinks.
    """
    if int(con.execute("PRAGMA auto_vacuum").fetchone()[0]) != 2:
        return 0
    before = int(con.execute("PRAGMA freelist_count").fetchone()[0])
    if before == 0:
        return 0
    # executescript steps the pragma to the end; execute() would free a single page.
    con.executescript("PRAGMA incremental_vacuum;")
    con.execute("PRAGMA wal_checkpoint(PASSIVE)").fetchall()
    return before - int(con.execute("PRAGMA freelist_count").fetchone()[0])


@dataclass(frozen=True)
class VacuumResult:
    """A store file before and after :func:`vacuum_store`."""

    store: str
    before: StoreSpace
    after: StoreSpace


def vacuum_store(url_or_path: str | Path) -> VacuumResult:
    """Rewrite a store file without free pages, with incremental auto-vacuum from then on.

    Rewrites the whole file (it needs about its size again in free disk space, and no other
    process may use the store meanwhile). Any revision this lamarckctl knows is accepted.

    Raises:
        StoreError: not a SQLite store file, or it is in use.
        SchemaVersionError: the store was written by a newer lamarckctl.
    """
    target = resolve(url_or_path)
    if target.path is None:
        raise StoreError("only a store file can be vacuumed; give its path")
    path = target.path
    if not path.is_file():
        raise StoreError(f"no store at {target.label}")
    from lamarckctl.store.migrate import probe_revision

    revision = probe_revision(target)
    if revision not in revisions():
        check_revision(revision, target.label)  # an empty file or a newer store: refused
    try:
        con = sqlite3.connect(str(path), timeout=BUSY_TIMEOUT_S, isolation_level=None)
        try:
            before = space_of(con, path)
            con.execute("PRAGMA auto_vacuum = INCREMENTAL")
            con.execute("VACUUM")
            con.execute(f"PRAGMA journal_size_limit = {WAL_LIMIT_BYTES}")
            con.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchall()
            after = space_of(con, path)
        finally:
            con.close()
    except sqlite3.DatabaseError as exc:
        raise describe_error(exc, target.label) from None
    return VacuumResult(target.label, before, after)
