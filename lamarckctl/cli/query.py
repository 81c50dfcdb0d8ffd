"""``lamarckctl query``: one read-only SQL statement on the store, as a table, JSON or CSV.

The store is opened read-only (SQLite ``mode=ro``) and a statement that would write is refused
before it runs. A store file is read with Python's sqlite3 alone (:mod:`lamarckctl.store.quick`),
so the command starts fast. Values come in through ``--param name=value`` and ``:name``
placeholders, bound by the database driver, never pasted into the SQL. The tables and views are
described in ``docs/store.md``; ``docs/queries.md`` has questions answered in SQL.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from typing import Any

import typer

from lamarckctl.cli.options import db_path
from lamarckctl.errors import ConfigError


def _cell(value: Any) -> Any:
    """A value as JSON/CSV/table can show it: blobs by size, non-finite floats as strings."""
    if isinstance(value, bytes | bytearray | memoryview):
        return f"<blob {len(value)} bytes>"
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return value


def query(
    ctx: typer.Context,
    sql: str = typer.Argument(..., help='One SQL statement, e.g. "SELECT * FROM run".'),
    param: list[str] = typer.Option(
        [],
        "--param",
        "-p",
        metavar="NAME=VALUE",
        help="A value for a :name placeholder (repeatable).",
    ),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON list of row objects."),
    as_csv: bool = typer.Option(False, "--csv", help="Print CSV with a header row."),
) -> None:
    """Run one read-only SQL statement on the store and print the rows (a table by default)."""
    from lamarckctl.store.quick import is_store_file, query_file
    from lamarckctl.store.readonly import parse_param

    if as_json and as_csv:
        raise ConfigError("give at most one of --json and --csv")
    params = dict(parse_param(p) for p in param)
    path = db_path(ctx)
    if is_store_file(path):
        result = query_file(path, sql, params)  # plain sqlite3: starts in milliseconds
    else:
        from lamarckctl.store import Store

        with Store.open(path, readonly=True) as store:
            result = store.query(sql, params)
    rows = [[_cell(v) for v in row] for row in result.rows]
    if as_json:
        if len(set(result.columns)) != len(result.columns):
            dup = sorted({c for c in result.columns if result.columns.count(c) > 1})
            raise ConfigError(
                f"--json needs distinct column names, {', '.join(dup)} repeat; alias them with AS"
            )
        records = [dict(zip(result.columns, row, strict=True)) for row in rows]
        sys.stdout.write(json.dumps(records, indent=2) + "\n")
    elif as_csv:
        writer = csv.writer(sys.stdout, lineterminator="\n")
        writer.writerow(result.columns)
        writer.writerows(["" if v is None else v for v in row] for row in rows)
    else:
        _table(result.columns, rows)
    sys.stdout.flush()


def _is_numeric(rows: list[list[Any]], i: int) -> bool:
    values = [r[i] for r in rows if r[i] is not None]
    return bool(values) and all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in values
    )


def _table(columns: tuple[str, ...], rows: list[list[Any]]) -> None:
    from lamarckctl.cli.console import err, print_table, table

    numeric = [c for i, c in enumerate(columns) if _is_numeric(rows, i)]
    # Only the numbers are kept whole: a query's columns are whatever it selects.
    t = table(columns, right=numeric, keys=())
    for row in rows:
        t.add_row(*("NULL" if v is None else str(v) for v in row))
    print_table(t)
    err.print(f"{len(rows)} row{'s' if len(rows) != 1 else ''}", markup=False)
