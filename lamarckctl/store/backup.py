"""A copy of a store made while it may be in use: SQLite's online backup API.

Copying the file with ``cp`` while a driver writes can catch a page half-written or leave the
write-ahead log behind. :func:`backup_store` asks SQLite for the copy instead
(``sqlite3.Connection.backup``): every page, read in one read transaction, so the copy holds
exactly the store as of one commit — every transaction whole or not at all — while drivers go
on writing (in WAL mode a reader never blocks a writer, nor a writer a reader). The copy is
written beside its destination under a temporary name and renamed into place once it is
complete, so a failed backup leaves no partial file where the backup should be.
"""

from __future__ import annotations

import os
import sqlite3
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy import Engine

from lamarckctl.errors import ConfigError, StoreError
from lamarckctl.store.schema import (
    check_read,
    guarded,
    make_engine,
    raw_sqlite,
    read_revision,
    resolve,
)

__all__ = ["BackupResult", "backup_store"]


@dataclass(frozen=True)
class BackupResult:
    """What a backup wrote.

    Attributes:
        source: the store copied.
        destination: the copy.
        revision: the copy's schema revision.
        bytes: the copy's size.
    """

    source: str
    destination: str
    revision: str | None
    bytes: int


def backup_store(source: str | Path, destination: Path, *, overwrite: bool = False) -> BackupResult:
    """Copy the store at ``source`` to ``destination`` with SQLite's online backup.

    Safe while a driver writes to ``source``: the copy is one consistent snapshot. ``source`` is
    only read (a read-only store will do); its revision may be older than this lamarckctl's.

    Raises:
        ConfigError: ``destination`` exists (and not ``overwrite``), is a directory, or cannot
            be written; or it is the source itself.
        StoreError: ``source`` is missing, not a store, or not a SQLite file.
    """
    target = resolve(source)
    if target.path is None:
        raise StoreError("only a store file can be backed up; give its path")
    if not target.path.is_file():
        raise StoreError(f"no store at {target.label}")
    if destination.is_dir():
        raise ConfigError(f"backup destination {destination} is a directory; give a file name")
    if destination.exists():
        if destination.resolve() == target.path.resolve():
            raise ConfigError("the backup destination is the store itself; give another file")
        if not overwrite:
            raise ConfigError(
                f"backup destination {destination} exists; give --force to write over it"
            )
    partial = destination.with_name(f".{destination.name}.partial")
    engine = make_engine(target, readonly=True)
    try:
        revision = _copy(engine, target.label, partial)
        os.replace(partial, destination)
    except OSError as exc:
        raise ConfigError(f"cannot write {destination}: {exc.strerror or exc}") from None
    finally:
        engine.dispose()
        partial.unlink(missing_ok=True)
    return BackupResult(target.label, str(destination), revision, destination.stat().st_size)


def _copy(engine: Engine, label: str, partial: Path) -> str | None:
    partial.unlink(missing_ok=True)
    if not partial.parent.is_dir():
        raise ConfigError(f"cannot write the backup: {partial.parent} is not a directory")
    with guarded(label), engine.connect() as conn:
        revision = read_revision(conn, label)  # refuses what is not a store
        copy = sqlite3.connect(partial)
        try:
            # pages=-1: every page in one step, under one read transaction: one snapshot.
            raw_sqlite(conn).backup(copy, pages=-1)
            # The copy holds the source's journal mode (WAL); leave it at rest, with no log.
            copy.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        finally:
            copy.close()
        check_read(conn, label)  # a store read at rest that a driver began writing meanwhile
    for suffix in ("-wal", "-shm"):
        partial.with_name(partial.name + suffix).unlink(missing_ok=True)
    return revision
