"""One SQL statement run read-only, for ``lamarckctl query`` and ``Store.query``.

On SQLite three locks are in place: a read-only store opens the file ``mode=ro`` (a store at
rest also ``immutable``: see :mod:`lamarckctl.store.schema`); the connection runs with ``PRAGMA
query_only``; and an authorizer admits only reads (SELECT, reading columns, functions and
table-valued functions such as ``json_each`` and ``pragma_table_info``, CTEs, EXPLAIN, and pragmas
that only read) while the statement is prepared, so a write is refused before anything runs, with a
message that says why. Parameters are bound by
the driver (``:name`` placeholders), never formatted into the SQL.
"""

from __future__ import annotations

import re
import sqlite3
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from lamarckctl.bounds import MAX_INTEGER
from lamarckctl.errors import ConfigError, QueryError, StoreError

__all__ = ["QueryResult", "run_sqlite_query", "parse_param"]


@dataclass(frozen=True)
class QueryResult:
    """The answer of a read-only SQL query: column names and rows of plain Python values."""

    columns: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...] = field(default_factory=tuple)


_READ_ACTIONS = {
    sqlite3.SQLITE_SELECT,
    sqlite3.SQLITE_READ,
    sqlite3.SQLITE_FUNCTION,
    getattr(sqlite3, "SQLITE_RECURSIVE", 33),
}
#: Pragmas that only read, whatever their argument (a table or index name, a row limit).
_READ_PRAGMAS_WITH_ARGUMENT = {
    "table_info",
    "table_xinfo",
    "table_list",
    "index_list",
    "index_info",
    "index_xinfo",
    "foreign_key_list",
    "foreign_key_check",
    "integrity_check",
    "quick_check",
}
#: Pragmas that read without an argument and would set something with one.
_READ_PRAGMAS_BARE = {
    "database_list",
    "collation_list",
    "function_list",
    "module_list",
    "pragma_list",
    "compile_options",
    "user_version",
    "schema_version",
    "application_id",
    "data_version",
    "encoding",
    "page_size",
    "page_count",
    "freelist_count",
    "max_page_count",
    "journal_mode",
    "auto_vacuum",
    "foreign_keys",
}
#: The schema tables. SQLite reports the first use, on a connection, of a table-valued function
#: (``json_each``, ``json_tree``, ``pragma_table_info``, ...) as an UPDATE of their columns
#: while it declares the function's columns; nothing is written, and only a SELECT gets there.
_SCHEMA_TABLES = {"sqlite_master", "sqlite_schema", "sqlite_temp_master", "sqlite_temp_schema"}

_TABLE_ACTIONS = {sqlite3.SQLITE_INSERT, sqlite3.SQLITE_UPDATE, sqlite3.SQLITE_DELETE}
#: SQLite errors that are the database failing, not the statement being wrong.
_RUNTIME = re.compile(
    r"locked|busy|disk|i/o|unable to open|malformed|corrupt|out of memory|interrupted|full",
    re.IGNORECASE,
)

_REFUSED = (
    "refused: queries are read-only and this statement would change the store ({what}); "
    "only reading statements run (SELECT, WITH ... SELECT, EXPLAIN, table-valued functions "
    "such as json_each and pragma_table_info)"
)


def _read_pragma(name: str | None, argument: str | None) -> bool:
    """Whether ``PRAGMA name(argument)`` (or the function ``pragma_name``) only reads."""
    name = (name or "").lower()
    return name in _READ_PRAGMAS_WITH_ARGUMENT or (name in _READ_PRAGMAS_BARE and argument is None)


def _authorizer(refused: list[str]) -> Any:
    """An authorizer that admits what only reads and records what it refuses.

    A statement is authorized action by action while it is prepared: a SELECT starts with
    ``SQLITE_SELECT``; whatever writes asks for an action outside :data:`_READ_ACTIONS` (an
    INSERT, UPDATE or DELETE of a table, CREATE, DROP, ATTACH, a pragma that sets something).
    Two actions are admitted only inside a SELECT, where SQLite asks for them without
    writing: the schema-table UPDATE of a table-valued function's first use
    (:data:`_SCHEMA_TABLES`) and the pragma behind a ``pragma_*`` table-valued function.
    """
    selecting = False

    def authorize(action: int, arg1: str | None, arg2: str | None, _db: Any, _trig: Any) -> int:
        nonlocal selecting
        if action == sqlite3.SQLITE_SELECT:
            selecting = True
        if action in _READ_ACTIONS:
            return sqlite3.SQLITE_OK
        if action == sqlite3.SQLITE_PRAGMA and _read_pragma(arg1, arg2):
            return sqlite3.SQLITE_OK
        if action == sqlite3.SQLITE_UPDATE and selecting and (arg1 or "").lower() in _SCHEMA_TABLES:
            return sqlite3.SQLITE_OK
        what = _ACTION_NAMES.get(action, f"action {action}")
        if action in _TABLE_ACTIONS and arg1:
            what += f" on {arg1}"
        elif action == sqlite3.SQLITE_PRAGMA and arg1:
            what += f" {arg1}" + (f" = {arg2}" if arg2 is not None else "")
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
            raise QueryError(f"query: {msg}{_did_you_mean(con, msg)}") from None
        raise StoreError(f"query failed: {msg}") from None
    finally:
        con.set_authorizer(None)
        if not readonly_connection:
            con.execute("PRAGMA query_only = OFF")
    return QueryResult(columns=columns, rows=rows)


_NO_SUCH_TABLE = re.compile(r"no such table: (?:\w+\.)?(\w+)")


def _did_you_mean(con: sqlite3.Connection, message: str) -> str:
    """``; did you mean `run`?`` for a misspelt table or view, else nothing."""
    import difflib

    match = _NO_SUCH_TABLE.search(message)
    if match is None:
        return ""
    try:
        names = [
            r[0]
            for r in con.execute(
                "SELECT name FROM sqlite_master WHERE type IN ('table', 'view') "
                "AND name NOT LIKE 'sqlite_%'"
            )
        ]
    except sqlite3.Error:
        return ""
    close = difflib.get_close_matches(match.group(1).lower(), names, n=1, cutoff=0.6)
    if close:
        return f"; did you mean `{close[0]}`? (docs/store.md lists the tables and views)"
    return "; docs/store.md lists the tables and views"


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
