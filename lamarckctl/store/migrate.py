"""Schema revisions of a store: upgrade it, say where it stands, check it matches the models.

These are what ``lamarckctl db upgrade|current|check`` run. Only :func:`upgrade_store` ever
writes, and only to move a store forward along the shipped revisions; a store from a newer
lamarckctl, or a database that is not a store, is refused untouched.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from sqlalchemy import Engine

from lamarckctl.errors import NotFoundError, SchemaVersionError, StoreError
from lamarckctl.store.models import Base
from lamarckctl.store.schema import (
    VERSION_TABLE,
    Target,
    alembic_config,
    guarded,
    head_revision,
    make_engine,
    raw_sqlite,
    read_revision,
    resolve,
    revisions,
)

__all__ = ["RevisionInfo", "UpgradeResult", "current_revision", "upgrade_store", "check_store"]


@dataclass(frozen=True)
class RevisionInfo:
    """Where a store stands: its revision, this lamarckctl's head, and what that means.

    ``state`` is ``current`` (at head), ``older`` (upgrade it), ``newer`` (written by a newer
    lamarckctl) or ``empty`` (no schema yet).
    """

    store: str
    revision: str | None
    head: str
    state: str


@dataclass(frozen=True)
class UpgradeResult:
    """What an upgrade did (or, with ``dry_run``, would do)."""

    store: str
    before: str | None
    after: str
    applied: tuple[str, ...]
    dry_run: bool


def _state(revision: str | None) -> str:
    if revision is None:
        return "empty"
    if revision == head_revision():
        return "current"
    return "older" if revision in revisions() else "newer"


def _pending(revision: str | None) -> tuple[str, ...]:
    known = revisions()
    start = 0 if revision is None else known.index(revision) + 1
    return tuple(known[start:])


def probe_revision(target: Target) -> str | None:
    """The revision of an existing store, read without changing a byte of it."""
    engine = make_engine(target, readonly=True)
    try:
        with guarded(target.label), engine.connect() as conn:
            return read_revision(conn, target.label)
    finally:
        engine.dispose()


def current_revision(url_or_path: str | Path) -> RevisionInfo:
    """The revision of the store at ``url_or_path`` (read-only).

    Raises:
        StoreError: no such file, not a store, or corrupt.
    """
    target = resolve(url_or_path)
    _require_file(target)
    revision = probe_revision(target)
    return RevisionInfo(target.label, revision, head_revision(), _state(revision))


def _require_file(target: Target) -> None:
    if target.path is not None and not target.path.exists():
        raise NotFoundError(
            f"no store at {target.label}; create one with `lamarckctl db upgrade {target.label}`"
        )
    if target.path is not None and target.path.is_dir():
        raise StoreError(f"{target.label} is a directory, not a store file")


def migrate_engine(engine: Engine, target: Target, revision: str = "head") -> None:
    """Run the shipped migrations on ``engine`` up to ``revision`` in one transaction."""
    with guarded(target.label), engine.connect() as conn:
        sqlite = target.is_sqlite
        if sqlite:
            # Batch migrations copy tables; with foreign keys enforced, dropping the old copy
            # would cascade or fail. They are checked as a whole at the end instead.
            raw_sqlite(conn).execute("PRAGMA foreign_keys = OFF")
        from alembic import command  # only an upgrade needs alembic's machinery

        try:
            with conn.begin():
                command.upgrade(alembic_config(conn), revision)
                if sqlite:
                    bad = conn.exec_driver_sql("PRAGMA foreign_key_check").fetchall()
                    if bad:
                        raise StoreError(
                            f"upgrading {target.label} broke {len(bad)} foreign keys "
                            f"(first in table {bad[0][0]}); nothing was changed"
                        )
        finally:
            if sqlite:
                raw_sqlite(conn).execute("PRAGMA foreign_keys = ON")


def upgrade_store(url_or_path: str | Path, *, dry_run: bool = False) -> UpgradeResult:
    """Bring the store at ``url_or_path`` to this lamarckctl's head revision.

    A missing SQLite file is created (a new, empty store). Already at head: nothing happens.

    Raises:
        SchemaVersionError: the store was written by a newer lamarckctl.
        StoreError: the database is not a store, or is corrupt.
    """
    target = resolve(url_or_path)
    if target.memory:
        raise StoreError("an in-memory store cannot be upgraded; give a file path")
    if target.path is not None and target.path.is_dir():
        raise StoreError(f"{target.label} is a directory, not a store file")
    exists = target.path is None or target.path.exists()
    before = probe_revision(target) if exists else None
    if _state(before) == "newer":
        raise SchemaVersionError(
            f"this store was written by a newer lamarckctl (revision {before}); "
            f"upgrade lamarckctl to use {target.label}"
        )
    pending = _pending(before)
    if dry_run or not pending:
        return UpgradeResult(target.label, before, head_revision(), pending, dry_run)
    engine = make_engine(target, readonly=False, create=True)
    try:
        migrate_engine(engine, target)
    finally:
        engine.dispose()
    return UpgradeResult(target.label, before, head_revision(), pending, False)


def check_store(url_or_path: str | Path, *, integrity: bool = False) -> list[str]:
    """Problems with the store at ``url_or_path``; an empty list means it is sound (read-only).

    Checks the revision is this lamarckctl's head, that the tables match the schema this
    lamarckctl expects, and with ``integrity`` SQLite's ``PRAGMA quick_check`` (reads every
    page: slow on a big store).
    """
    info = current_revision(url_or_path)
    if info.state != "current":
        hint = {
            "older": f"run `lamarckctl db upgrade {info.store}`",
            "newer": "it was written by a newer lamarckctl",
            "empty": f"run `lamarckctl db upgrade {info.store}` to make it a store",
        }[info.state]
        return [f"revision {info.revision or 'none'} is not head {info.head}: {hint}"]
    from alembic.autogenerate import compare_metadata
    from alembic.migration import MigrationContext

    target = resolve(url_or_path)
    engine = make_engine(target, readonly=True)
    problems: list[str] = []
    try:
        with guarded(target.label), engine.connect() as conn:
            ctx = MigrationContext.configure(
                conn, opts={"version_table": VERSION_TABLE, "compare_type": True}
            )
            for diff in compare_metadata(ctx, Base.metadata):
                problems.append(f"schema differs from revision {info.head}: {_describe(diff)}")
            if integrity and target.is_sqlite:
                rows = conn.exec_driver_sql("PRAGMA quick_check").fetchall()
                problems.extend(f"integrity: {r[0]}" for r in rows if r[0] != "ok")
    finally:
        engine.dispose()
    return problems


def _describe(diff: object) -> str:
    """An alembic autogenerate diff as words: ``remove_column run colour``."""
    if isinstance(diff, list):  # column modifications come as a list of tuples
        return "; ".join(_describe(d) for d in diff)
    if isinstance(diff, tuple) and diff:
        names = [
            x if isinstance(x, str) else str(x.name)
            for x in diff[1:]
            if isinstance(x, str) or getattr(x, "name", None)
        ]
        return " ".join([str(diff[0]), *names[:3]])
    return str(diff)
