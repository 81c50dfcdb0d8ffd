"""A store file as SQLite itself sees it: read-only connections, at rest or being written.

Only the standard library (no SQLAlchemy, no numpy), so that ``lamarckctl query`` can open a store
in a few milliseconds (:mod:`.quick`); :mod:`.schema` builds its engines on the same pieces. The
rules are those of :mod:`.schema`: a read-only connection opens the file ``mode=ro``, and as
``immutable`` when the store is at rest (WAL mode, no ``-wal`` or rollback journal beside it);
such a read takes no lock, so it is refused afterwards if the file changed meanwhile.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path
from urllib.parse import quote

from lamarckctl.errors import StoreError

__all__ = [
    "BUSY_TIMEOUT_S",
    "ReadConnection",
    "stamp",
    "wal_path",
    "read_at_rest",
    "connect_readonly",
    "changed_since_opened",
    "describe_sqlite_error",
]

BUSY_TIMEOUT_S = 30.0


class ReadConnection(sqlite3.Connection):
    """A read-only connection; one made while its store was at rest reads the file as immutable.

    Attributes:
        path: the store file.
        stamp: the file's (mtime ns, size) when an immutable connection was made; None for one
            that reads through the write-ahead log.
    """

    path: Path
    stamp: tuple[int, int] | None = None


def stamp(path: Path) -> tuple[int, int]:
    """The file's (modification time in ns, size)."""
    st = path.stat()
    return (st.st_mtime_ns, st.st_size)


def wal_path(path: Path) -> Path:
    """The write-ahead log SQLite keeps next to a store file while it is open."""
    return path.with_name(path.name + "-wal")


def read_at_rest(path: Path) -> bool:
    """Whether a read-only open of ``path`` reads the file as immutable (see the module doc).

    True for a SQLite file in WAL mode (header bytes 18 and 19 are 2) with no ``-wal`` file and
    no rollback journal beside it: nothing has it open for writing, and every commit is in it.
    """
    if wal_path(path).exists() or path.with_name(path.name + "-journal").exists():
        return False
    try:
        with path.open("rb") as f:
            header = f.read(20)
    except OSError:
        return False  # SQLite's own open says what is wrong
    return header[:16] == b"SQLite format 3\x00" and header[18:20] == b"\x02\x02"


def connect_readonly(path: Path) -> ReadConnection:
    """A read-only connection to ``path``, decided now: immutable at rest, else through the log.

    Raises:
        sqlite3.Error: SQLite cannot open it (see :func:`describe_sqlite_error`).
    """
    uri = f"file:{quote(str(path.resolve()))}?mode=ro"
    st = stamp(path) if path.exists() else None
    at_rest = st is not None and read_at_rest(path)
    con = sqlite3.connect(
        uri + ("&immutable=1" if at_rest else ""),
        uri=True,
        timeout=BUSY_TIMEOUT_S,
        check_same_thread=False,
        isolation_level=None,
        factory=ReadConnection,
    )
    assert isinstance(con, ReadConnection)
    con.path, con.stamp = path, (st if at_rest else None)
    return con


def changed_since_opened(con: sqlite3.Connection) -> bool:
    """Whether an immutable read's file changed since its connection was made."""
    if not isinstance(con, ReadConnection) or con.stamp is None:
        return False
    try:
        return stamp(con.path) != con.stamp
    except OSError:
        return True


def describe_sqlite_error(msg: str, label: str) -> StoreError | None:
    """A one-line :class:`StoreError` for what SQLite said opening or reading ``label``.

    None for a message that is none of the failures of a store file (the caller words it).
    """
    low = msg.lower()
    if "file is not a database" in low or "file is encrypted" in low:
        return StoreError(f"{label} is not a lamarckctl store (not a SQLite database)")
    if "malformed" in low or "corrupt" in low:
        return StoreError(f"{label} is corrupt ({msg}); restore it from a backup")
    if "unable to open" in low and wal_path(Path(label)).exists():
        return StoreError(
            f"cannot read {label}: a driver is writing it, or was killed while it was, and its "
            f"write-ahead log {wal_path(Path(label)).name} cannot be read here (no -shm file "
            "beside it, and its directory is read-only); copy the store with its -wal file "
            "to a writable place and read it there"
        )
    if "unable to open" in low:
        return StoreError(f"cannot open {label} ({msg}); check the path and its permissions")
    if "locked" in low or "busy" in low:
        return StoreError(f"{label} is locked by another process ({msg}); try again")
    return None
