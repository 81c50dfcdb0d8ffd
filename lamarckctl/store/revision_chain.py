"""The schema revisions this lamarckctl knows, read from its migration scripts without alembic.

Opening a store needs only the head revision (to refuse an older or newer store); alembic's own
script directory (which imports every script, and half a second of alembic and SQLAlchemy) is
for upgrading (:mod:`.migrate`). The scripts' ``revision`` and ``down_revision`` lines form one
chain; ``tests/store/test_store_migrations.py`` checks this reading against alembic's.
"""

from __future__ import annotations

import re
import sqlite3
from functools import lru_cache
from pathlib import Path

from lamarckctl.errors import SchemaVersionError, StoreError

__all__ = [
    "VERSION_TABLE",
    "migrations_dir",
    "revisions",
    "head_revision",
    "check_revision",
    "read_sqlite_revision",
]

VERSION_TABLE = "lamarckctl_alembic_version"

_REVISION_LINE = re.compile(
    r"^(down_revision|revision)\s*(?::[^=]*)?=\s*(None|['\"]([^'\"]+)['\"])\s*$", re.M
)


def migrations_dir() -> Path:
    """The directory of the alembic scripts (installed package, or the source tree's)."""
    try:
        import lamarckctl.migrations as pkg

        return Path(pkg.__file__).resolve().parent
    except ImportError:
        # Running from a source tree that was never installed.
        here = Path(__file__).resolve().parents[2] / "migrations"
        if (here / "env.py").is_file():
            return here
        raise StoreError(
            "the store migrations are missing from this installation; reinstall lamarckctl"
        ) from None


@lru_cache(maxsize=1)
def _chain() -> tuple[str, ...]:
    """The shipped revisions, oldest first, from the scripts' ``revision`` lines."""
    parent: dict[str, str | None] = {}
    for script in sorted((migrations_dir() / "versions").glob("*.py")):
        found = {m.group(1): m.group(3) for m in _REVISION_LINE.finditer(script.read_text("utf-8"))}
        if found.get("revision"):
            parent[str(found["revision"])] = found.get("down_revision")
    children = {p: r for r, p in parent.items()}
    chain: list[str] = []
    at = children.get(None)
    while at is not None:
        chain.append(at)
        at = children.get(at)
    if not chain or len(chain) != len(parent):
        raise StoreError(
            "the store migrations of this installation are not one chain; reinstall lamarckctl"
        )
    return tuple(chain)


def revisions() -> list[str]:
    """Every revision this lamarckctl knows, oldest first."""
    return list(_chain())


def head_revision() -> str:
    """The revision this lamarckctl writes."""
    return _chain()[-1]


def check_revision(revision: str | None, label: str) -> None:
    """Refuse a store that is empty, older or newer than this lamarckctl's head revision.

    Raises:
        StoreError: an empty database.
        SchemaVersionError: an older revision (upgrade it) or an unknown one (newer software).
    """
    head = head_revision()
    if revision == head:
        return
    if revision is None:
        raise StoreError(
            f"{label} is an empty database, not a lamarckctl store; "
            f"run `lamarckctl db upgrade {label}` to make it one"
        )
    if revision in revisions():
        raise SchemaVersionError(
            f"store {label} has schema revision {revision}, this lamarckctl needs {head}: "
            f"run `lamarckctl db upgrade {label}`"
        )
    raise SchemaVersionError(
        f"this store was written by a newer lamarckctl (revision {revision}); "
        f"upgrade lamarckctl to open {label}"
    )


def read_sqlite_revision(con: sqlite3.Connection, label: str) -> str | None:
    """A SQLite store's revision, read on a plain connection; None for an empty database.

    The rules of :func:`lamarckctl.store.schema.read_revision`, without SQLAlchemy.

    Raises:
        StoreError: the database has tables but is not a lamarckctl store, or a damaged
            version table.
    """
    tables = sorted(
        r[0]
        for r in con.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'"
        )
    )
    if VERSION_TABLE not in tables:
        if tables:
            raise StoreError(
                f"{label} is not a lamarckctl store: it has tables ({', '.join(tables[:3])}"
                f"{', ...' if len(tables) > 3 else ''}) but no {VERSION_TABLE} table"
            )
        return None
    rows = con.execute(f"SELECT version_num FROM {VERSION_TABLE}").fetchall()
    if len(rows) != 1:
        raise StoreError(f"{label} is damaged: {VERSION_TABLE} holds {len(rows)} rows, expected 1")
    return str(rows[0][0])
