"""How a table fits a terminal: which column gives way, and when a table turns into records.

Pure layout, no printing: :func:`fit` takes the columns and the cells of a table and a width,
and returns a :class:`Layout` that :mod:`lamarckctl.cli.console` prints. The rules, in order,
stop at the first that fits:

1. every column at its natural width;
2. the *kept* columns (those that identify a row: run, experiment, condition, seed, ...; and
   numbers) at their natural width, the other columns wrapped, none narrower than its
   longest word;
3. as 2, and a number with an interval (``0.12 [-0.3, 0.5]``) on two lines, the value above
   its interval (an interval is never broken inside), in every row of a column that needs it;
4. as 3, with conditions shortened (``darwin,no-novelty`` → ``darwin``, ``lamarck,novelty`` →
   ``lamarck+nov``; :func:`short_condition`);
5. one record per row: its identifying cells as a heading, then one line per other column.

So a cell that identifies a row, and a number, is never cut or ellipsised at any width.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["Layout", "fit", "short_condition", "GAP", "KEY_HEADERS", "CONDITION_HEADERS"]

#: Columns between two columns of a table.
GAP = 2
#: Headers of the columns that identify a row: never cut, never wrapped.
KEY_HEADERS = frozenset(
    {"run", "experiment", "condition", "seed", "a", "b", "test", "id", "name", "individual"}
)
#: Headers of the columns that hold a condition (or a group of one), shortened by rule 4.
CONDITION_HEADERS = frozenset({"condition", "a", "b"})

_INTERVAL = re.compile(r" (?=\[)")
_CONDITION = re.compile(r",(no-novelty|novelty)\b")


def short_condition(label: str) -> str:
    """``darwin,no-novelty`` → ``darwin``, ``lamarck,novelty:more`` → ``lamarck+nov:more``."""
    return _CONDITION.sub(lambda m: "" if m.group(1) == "no-novelty" else "+nov", label)


@dataclass(frozen=True)
class Layout:
    """How to print a table.

    Attributes:
        widths: each column's content width (None: the records of rule 5).
        rows: the cells to print (intervals split onto two lines, conditions shortened).
        shortened: whether conditions were shortened (the caller says so once).
    """

    widths: tuple[int, ...] | None
    rows: tuple[tuple[str, ...], ...]
    shortened: bool


def _words(text: str) -> list[str]:
    return [w for line in text.split("\n") for w in line.split(" ")] or [""]


def _width(text: str) -> int:
    return max((len(line) for line in text.split("\n")), default=0)


def _split_interval(cell: str) -> str:
    """A cell with an interval, the interval on a line of its own."""
    return _INTERVAL.sub("\n", cell, count=1)


def _interval_width(cell: str) -> int:
    return max(len(part) for part in _INTERVAL.split(cell, maxsplit=1))


def fit(
    headers: Sequence[str],
    rows: Sequence[Sequence[str]],
    width: int,
    kept: Sequence[bool],
) -> Layout:
    """The layout of a table in ``width`` columns (the rules of the module).

    Args:
        headers: the column headers.
        rows: the cells, as text (one per column).
        width: the terminal's width in characters.
        kept: per column, whether it is kept whole (identifying columns and numbers).
    """
    n = len(headers)
    body = tuple(tuple(r) for r in rows)
    gaps = GAP * max(0, n - 1)

    def natural(i: int, cells: Sequence[Sequence[str]]) -> int:
        head = max(len(w) for w in _words(headers[i]))
        return max([head, *(_width(r[i]) for r in cells)])

    def least(i: int, cells: Sequence[Sequence[str]], intervals: bool) -> int:
        if kept[i]:
            if intervals:
                head = max(len(w) for w in _words(headers[i]))
                return max([head, *(_interval_width(r[i]) for r in cells)])
            return natural(i, cells)
        return max(len(w) for text in (headers[i], *(r[i] for r in cells)) for w in _words(text))

    for shortened in (False, True):
        cells = body
        if shortened:
            short = [h in CONDITION_HEADERS for h in headers]
            if not any(short):
                break
            cells = tuple(
                tuple(short_condition(c) if short[i] else c for i, c in enumerate(r)) for r in body
            )
            if cells == body:
                break
        full = [natural(i, cells) for i in range(n)]
        if not shortened and sum(full) + gaps <= width:
            return Layout(tuple(full), cells, False)
        for intervals in (False, True):
            low = [least(i, cells, intervals) for i in range(n)]
            if sum(low) + gaps > width:
                continue
            widths = _shrink(full, low, width - gaps)
            # A column too narrow for one of its intervals has all of them on a line of their own.
            split = [kept[i] and widths[i] < full[i] for i in range(n)]
            out = tuple(
                tuple(_split_interval(c) if split[i] else c for i, c in enumerate(r)) for r in cells
            )
            return Layout(tuple(widths), out, shortened)
    return Layout(None, body, False)


def _shrink(full: list[int], low: list[int], room: int) -> list[int]:
    """Widths between ``low`` and ``full`` summing to at most ``room``: the widest give first."""
    widths = list(full)
    while sum(widths) > room:
        slack = [(w - lo, i) for i, (w, lo) in enumerate(zip(widths, low, strict=True)) if w > lo]
        if not slack:
            break
        # The column with the most room above its minimum gives one character at a time.
        _, i = max(slack)
        widths[i] -= 1
    return widths
