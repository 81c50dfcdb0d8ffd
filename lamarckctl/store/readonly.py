"""One SQL statement run read-only, for ``lamarckctl query`` and ``Store.query``.

On SQLite three locks are in place: a read-only store opens the file ``mode=ro`` (a store at
rest also ``immutable``: see :mod:`lamarckctl.store.schema`); the connection runs with ``PRAGMA
query_only``; and an authorizer admits only reads (SELECT, reading columns, functions, recursive
CTEs and introspection pragmas) while the statement is prepared, so a write is refused before
anything runs, with a message that says why. Parameters are bound by
the driver (``:name`` placeholders), never formatted into the SQL.
"""

from __future__ import annotations

import re
import sqlite3
from collections.abc import Mapping, Sequence
from typing import Any

from lamarckctl.errors import ConfigError, QueryError, StoreError
from lamarckctl.store.records import MAX_INTEGER, QueryResult

__all__ = ["run_sqlite_query", "parse_param"]

_READ_ACTIONS = {
    sqlite3.SQLITE_SELECT,
    sqlite3.SQLITE_READ,
    sqlite3.SQLITE_FUNCTION,
    getattr(sqlite3, "SQLITE_RECURSIVE", 33),
}
# Pragmas that only describe the schema; any other pragma (or a pragma with a value) may write.
_READ_PRAGMAS = {
    "table_info",
    "table_xinfo",
    "table_list",
    "index_list",
    "index_info",
    "index_xinfo",
    "foreign_key_list",
    "database_list",
    "collation_list",
    "function_list",
    "pragma_list",
}

_TABLE_ACTIONS = {sqlite3.SQLITE_INSERT, sqlite3.SQLITE_UPDATE, sqlite3.SQLITE_DELETE}
#: SQLite errors that are the database failing, not the statement being wrong.
_RUNTIME = re.compile(
    r"locked|busy|disk|i/o|unable to open|malformed|corrupt|out of memory|interrupted|full",
    re.IGNORECASE,
)

_REFUSED = (
    "refused: queries are read-only and this statement would change the store ({what}); "
    "only SELECT (and WITH ... SELECT) statements run"
)


def _authorizer(refused: list[str]) -> Any:
    def authorize(action: int, arg1: str | None, arg2: str | None, _db: Any, _trig: Any) -> int:
        if action in _READ_ACTIONS:
            return sqlite3.SQLITE_OK
        if action == sqlite3.SQLITE_PRAGMA and arg1 is not None and arg1.lower() in _READ_PRAGMAS:
            return sqlite3.SQLITE_OK
        what = _ACTION_NAMES.get(action, f"action {action}")
        if action in _TABLE_ACTIONS and arg1:
            what += f" on {arg1}"
        elif action == sqlite3.SQLITE_PRAGMA and arg1:
            what += f" {arg1}"
        refused.append(what)
        return sqlite3.SQLITE_DENY

    return authorize


_ACTION_NAMES = {
    getattr(sqlite3, "SQLITE_" + name): name.lower().replace("_", " ")
    for name in [
        "CREATE_INDEX",
        "CREATE_TABLE",
        "CREATE_TEMP_INDEX",
        "CREATE_TEMP_TABLE",
        "CREATE_TEMP_TRIGGER",
        "CREATE_TEMP_VIEW",
        "CREATE_TRIGGER",
        "CREATE_VIEW",
        "DELETE",
        "DROP_INDEX",
        "DROP_TABLE",
        "DROP_TEMP_INDEX",
        "DROP_TEMP_TABLE",
        "DROP_TEMP_TRIGGER",
        "DROP_TEMP_VIEW",
        "DROP_TRIGGER",
        "DROP_VIEW",
        "INSERT",
        "PRAGMA",
        "TRANSACTION",
        "UPDATE",
        "ATTACH",
        "DETACH",
        "ALTER_TABLE",
        "REINDEX",
        "ANALYZE",
        "CREATE_VTABLE",
        "DROP_VTABLE",
        "SAVEPOINT",
    ]
    if hasattr(sqlite3, "SQLITE_" + name)
}


def run_sqlite_query(
    con: sqlite3.Connection,
    sql: str,
    params: Mapping[str, Any] | Sequence[Any] | None = None,
    *,
    readonly_connection: bool = False,
) -> QueryResult:
    """Run one statement on ``con`` with writes refused; the connection is left as it was.

    Args:
        con: an SQLite connection outside any transaction.
        sql: one statement, with ``:name`` (or ``?``) placeholders.
        params: the values bound to the placeholders.
        readonly_connection: ``con`` belongs to a read-only store (its ``query_only`` stays on).

    Raises:
        QueryError: the statement is empty, not a single statement, would write, does not
            parse, names what does not exist, or does not match its parameters (the user's
            input is what is wrong).
        StoreError: the database failed while running it (locked, damaged, I/O).
    """
    if not sql.strip():
        raise QueryError("query: the SQL statement is empty")
    refused: list[str] = []
    con.execute("PRAGMA query_only = ON")
    con.set_authorizer(_authorizer(refused))
    try:
        cur = con.execute(sql, params if params is not None else ())
        columns = tuple(d[0] for d in cur.description or ())
        rows = tuple(tuple(r) for r in cur.fetchall())
    except sqlite3.Warning as exc:  # "You can only execute one statement at a time."
        raise QueryError(f"query: give exactly one SQL statement ({exc})") from None
    except OverflowError:
        raise QueryError(
            f"query: a parameter is outside SQLite's integer range (at most {MAX_INTEGER})"
        ) from None
    except sqlite3.ProgrammingError as exc:
        msg = str(exc)
        if "one statement" in msg:
            raise QueryError("query: give exactly one SQL statement") from None
        if "binding" in msg.lower() or "supplied" in msg.lower():
            raise QueryError(f"query: parameters do not match the statement ({msg})") from None
        raise QueryError(f"query: {msg}") from None
    except sqlite3.DatabaseError as exc:
        msg = str(exc)
        if refused or "not authorized" in msg:
            raise QueryError(_REFUSED.format(what=refused[0] if refused else msg)) from None
        if "readonly" in msg or "read-only" in msg:
            raise QueryError(_REFUSED.format(what=msg)) from None
        if isinstance(exc, sqlite3.OperationalError) and not _RUNTIME.search(msg):
            raise QueryError(f"query: {msg}") from None
        raise StoreError(f"query failed: {msg}") from None
    finally:
        con.set_authorizer(None)
        if not readonly_connection:
            con.execute("PRAGMA query_only = OFF")
    return QueryResult(columns=columns, rows=rows)


def parse_param(item: str) -> tuple[str, Any]:
    """``name=value`` → (name, value); the value becomes an int or float when it reads as one.

    ``name=str:007`` keeps a string that would otherwise parse as a number; ``name=null`` is
    NULL.

    Raises:
        ConfigError: no ``=``, or an empty name.
    """
    name, sep, value = item.partition("=")
    name = name.strip().lstrip(":")
    if not sep or not name:
        raise ConfigError(f"--param {item!r}: expected name=value")
    if value.startswith("str:"):
        return name, value[4:]
    if value == "null":
        return name, None
    digits = value[1:] if value[:1] in "+-" else value
    if digits.isascii() and digits.isdigit():
        number = int(value) if len(digits) <= 19 else None
        if number is None or abs(number) > MAX_INTEGER:
            raise ConfigError(
                f"--param {name}: {value[:24]}{'...' if len(value) > 24 else ''} is outside "
                f"SQLite's integer range (at most {MAX_INTEGER}); prefix it with str: "
                "to pass it as text"
            )
        return name, number
    try:
        return name, float(value)
    except ValueError:
        return name, value
