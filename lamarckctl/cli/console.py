"""The one place that prints: data on stdout, progress and messages on stderr.

Every table of every command is made by :func:`table` and printed by :func:`print_table`: one
style (a rule under the header, no borders), numbers right-aligned, at the terminal's width on a
terminal and at the table's natural width into a file or pipe.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterable
from typing import Any

from rich import box
from rich.console import Console
from rich.table import Table

__all__ = ["out", "err", "print_json", "table", "print_table"]

#: Data (tables, JSON) goes to stdout. Into a file or pipe rich would assume 80 columns and
#: squeeze wide tables; there, tables print at their natural width instead.
out = Console(highlight=False, soft_wrap=True, width=None if sys.stdout.isatty() else 1000)
#: Progress, logs and messages go to stderr.
err = Console(stderr=True, highlight=False, soft_wrap=True)


def print_json(obj: Any) -> None:
    """Print ``obj`` as JSON on stdout (plain, no markup, so it always parses)."""
    sys.stdout.write(json.dumps(obj, indent=2, sort_keys=True, default=str) + "\n")
    sys.stdout.flush()


def table(
    columns: Iterable[str],
    *,
    right: Iterable[str] = (),
    title: str | None = None,
    show_header: bool = True,
) -> Table:
    """An empty table in the one style of the CLI.

    Args:
        columns: the column headers, in order.
        right: the headers of the columns to right-align (numbers).
        title: a title above the table, left-aligned.
        show_header: whether to print the header row (off for key–value tables).
    """
    from rich.text import Text

    t = Table(
        box=box.SIMPLE_HEAD,
        title=title,
        title_justify="left",
        show_header=show_header,
        show_edge=False,
        pad_edge=False,
    )
    numeric = set(right)
    for col in columns:
        # Text, not str: a header is never read as markup.
        t.add_column(Text(col), justify="right" if col in numeric else "left")
    return t


def print_table(t: Table) -> None:
    """Print a table on stdout: fitted to a terminal, at its natural width into a pipe."""
    if out.is_terminal:
        out.print(t)
        return
    from rich.measure import Measurement

    # A file or pipe has no width, and rich's default of 80 columns would cut cells.
    wide = Console(width=1000, highlight=False)
    width = Measurement.get(wide, wide.options, t).maximum
    Console(width=width, highlight=False, soft_wrap=True).print(t)
