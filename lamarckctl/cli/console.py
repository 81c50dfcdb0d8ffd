"""The one place that prints: data on stdout, progress and messages on stderr.

Every table of every command is made by :func:`table` and printed by :func:`print_table`: one
style (a rule under the header, no borders), numbers right-aligned. On a terminal (or with
``COLUMNS`` set) a table fits its width by the rules of :mod:`lamarckctl.cli.fit`: the columns
that identify a row and the numbers are never cut; into a file or pipe it prints at its natural
width.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Iterable
from typing import Any

from rich import box
from rich.console import Console, Group
from rich.table import Table
from rich.text import Text

__all__ = [
    "out",
    "err",
    "print_json",
    "table",
    "print_table",
    "render_table",
    "FitTable",
    "table_width",
    "SHORTENED",
]

#: Data (tables, JSON) goes to stdout. Into a file or pipe rich would assume 80 columns and
#: squeeze wide tables; there, tables print at their natural width instead.
out = Console(highlight=False, soft_wrap=True, width=None if sys.stdout.isatty() else 1000)
#: Progress, logs and messages go to stderr.
err = Console(stderr=True, highlight=False, soft_wrap=True)


def print_json(obj: Any) -> None:
    """Print ``obj`` as JSON on stdout (plain, no markup, so it always parses)."""
    sys.stdout.write(json.dumps(obj, indent=2, sort_keys=True, default=str) + "\n")
    sys.stdout.flush()


class FitTable:
    """A table's columns and cells, laid out to the width when it is printed.

    Attributes:
        headers: the column headers.
        right: the headers of the right-aligned (number) columns.
        keys: the headers of the columns that identify a row.
        title: a line above the table.
        show_header: whether the header row is printed.
        rows: the cells added so far, as text.
    """

    def __init__(
        self,
        headers: Iterable[str],
        right: Iterable[str],
        keys: Iterable[str] | None,
        title: str | None,
        show_header: bool,
    ) -> None:
        from lamarckctl.cli.fit import KEY_HEADERS

        self.headers = tuple(headers)
        self.right = frozenset(right)
        self.keys = frozenset(keys) if keys is not None else KEY_HEADERS & set(self.headers)
        self.title = title
        self.show_header = show_header
        self.rows: list[tuple[str, ...]] = []

    def add_row(self, *cells: Any) -> None:
        """Add a row; every cell is shown as its text (never read as markup)."""
        if len(cells) != len(self.headers):
            raise ValueError(f"a row of {len(cells)} cells for {len(self.headers)} columns")
        self.rows.append(tuple(c.plain if isinstance(c, Text) else str(c) for c in cells))


def table(
    columns: Iterable[str],
    *,
    right: Iterable[str] = (),
    keys: Iterable[str] | None = None,
    title: str | None = None,
    show_header: bool = True,
) -> FitTable:
    """An empty table in the one style of the CLI.

    Args:
        columns: the column headers, in order.
        right: the headers of the columns to right-align (numbers, never cut).
        keys: the headers of the columns that identify a row (never cut); default: those of
            :data:`~lamarckctl.cli.fit.KEY_HEADERS` among ``columns``.
        title: a title above the table, left-aligned.
        show_header: whether to print the header row (off for key–value tables).
    """
    return FitTable(columns, right, keys, title, show_header)


def table_width() -> int | None:
    """The width tables fit: the terminal's, or ``COLUMNS`` when set; None into a pipe."""
    columns = os.environ.get("COLUMNS", "")
    if columns.isdigit() and int(columns) > 0:
        return int(columns)
    return out.width if out.is_terminal else None


def print_table(t: FitTable) -> None:
    """Print a table on stdout: fitted to the width of :func:`table_width`, else natural."""
    width = table_width()
    rendered, shortened = render_table(t, width)
    if shortened:
        err.print(SHORTENED, markup=False)
    Console(width=width or 10**4, highlight=False).print(rendered)
    sys.stdout.flush()


#: What a table with shortened conditions says on stderr.
SHORTENED = (
    "conditions shortened to fit: INHERITANCE is INHERITANCE,no-novelty, "
    "INHERITANCE+nov is INHERITANCE,novelty"
)


def render_table(t: FitTable, width: int | None) -> tuple[Group, bool]:
    """A table laid out for ``width`` columns (None: its natural width), ready to print.

    Returns:
        The renderable (its title, then the table or its records) and whether conditions
        were shortened to fit (:data:`SHORTENED` says how).
    """
    from lamarckctl.cli.fit import GAP, fit

    kept = [h in t.keys or h in t.right for h in t.headers]
    layout = fit(t.headers, t.rows, width if width is not None else 10**6, kept)
    parts: list[Any] = []
    if t.title:
        # Above the table at the terminal's width, not wrapped to the table's.
        parts.append(Text(t.title, style="italic"))
    if layout.widths is None:
        parts.extend(_records(t))
        return Group(*parts), False
    rt = Table(
        box=box.SIMPLE_HEAD,
        show_header=t.show_header,
        show_edge=False,
        pad_edge=False,
        padding=(0, GAP - 1, 0, 0),
        collapse_padding=True,
    )
    for header, w in zip(t.headers, layout.widths, strict=True):
        rt.add_column(
            Text(header),
            justify="right" if header in t.right else "left",
            width=w,
            overflow="fold",
        )
    for row in layout.rows:
        rt.add_row(*(Text(c) for c in row))
    parts.append(rt)
    return Group(*parts), layout.shortened


def _records(t: FitTable) -> list[Text]:
    """A table too wide for the terminal: one record per row, nothing cut."""
    keys = [i for i, h in enumerate(t.headers) if h in t.keys]
    rest = [i for i in range(len(t.headers)) if i not in keys]
    pad = max((len(t.headers[i]) for i in rest), default=0)
    lines: list[Text] = []
    for n, row in enumerate(t.rows):
        if n:
            lines.append(Text(""))
        heading = " · ".join(f"{t.headers[i]} {row[i]}" for i in keys) or f"row {n + 1}"
        lines.append(Text(heading, style="bold"))
        lines.extend(Text(f"  {t.headers[i]:<{pad}}  {row[i]}") for i in rest)
    return lines
