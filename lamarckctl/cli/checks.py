"""The rules every value a user types is checked by, one per kind, before any work starts.

- **Numbers** are bounded on both sides, and the message names the bounds:
  ``--depth: must be 1..12 levels, got 500``. Ids and seeds are bounded by what the store holds
  (SQLite's 64-bit integers).
- **Text** given as an option or argument is never empty (:class:`~lamarckctl.cli.command.
  LamarckCommand` applies that rule to every text parameter).
- **Outputs**: a missing directory on the way to an output is created; an existing file is
  written over only with ``--force``, otherwise the command refuses before writing anything.

A broken rule is a :class:`~lamarckctl.errors.ConfigError`: one line, exit code 2, nothing
changed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from lamarckctl.bounds import MAX_INTEGER
from lamarckctl.errors import ConfigError

__all__ = [
    "bounded",
    "bounded_float",
    "store_id",
    "seed",
    "param_name",
    "short",
    "output_file",
    "output_dir",
]

Callback = Callable[[Any, Any, Any], Any]


def param_name(param: Any) -> str:
    """How a message names a parameter: its long option (``--seed``) or its metavar (``ID``)."""
    opts = [o for o in getattr(param, "opts", ()) if o.startswith("--")]
    if opts and getattr(param, "param_type_name", "") == "option":
        return opts[0]
    return str(param.metavar or (param.name or "value").upper())


def short(value: Any) -> str:
    """A value for a message: long numbers and strings cut to a readable length."""
    try:
        text = str(value)
    except ValueError:  # an integer beyond Python's int-to-text limit
        return "a number of over 4300 digits"
    return text if len(text) <= 24 else f"{text[:21]}... ({len(text)} characters)"


def _values(value: Any) -> Iterable[Any]:
    if value is None:
        return ()
    return value if isinstance(value, list | tuple) else (value,)


def bounded(lo: int, hi: int, unit: str = "") -> Callback:
    """A Typer callback refusing integers outside ``lo..hi`` (each item of a repeated option).

    Args:
        lo, hi: the inclusive bounds.
        unit: what the number counts, for the message (``levels``, ``pixels``).
    """
    what = f" {unit}" if unit else ""

    def check(ctx: Any, param: Any, value: Any) -> Any:
        for v in _values(value):
            if not lo <= v <= hi:
                raise ConfigError(f"{param_name(param)}: must be {lo}..{hi}{what}, got {short(v)}")
        return value

    return check


def bounded_float(lo: float, hi: float, unit: str = "") -> Callback:
    """A Typer callback refusing numbers outside ``(lo, hi]`` (and NaN and infinities)."""
    what = f" {unit}" if unit else ""

    def check(ctx: Any, param: Any, value: Any) -> Any:
        for v in _values(value):
            if not (math.isfinite(v) and lo < v <= hi):
                raise ConfigError(
                    f"{param_name(param)}: must be above {lo:g} and at most {hi:g}{what}, "
                    f"got {short(v)}"
                )
        return value

    return check


#: Ids of experiments, runs and individuals: what the store can hold.
store_id = bounded(1, MAX_INTEGER, "(an id of the store)")
#: Root seeds: non-negative, and stored with the run.
seed = bounded(0, MAX_INTEGER)


def output_file(path: Path, option: str, force: bool) -> Path:
    """Check an output file can be written, and create the directories on the way to it.

    Raises:
        ConfigError: ``path`` is a directory, a parent is a file, or ``path`` exists and
            ``force`` is not given.
    """
    if path.is_dir():
        raise ConfigError(f"{option} {path}: is a directory; give a file name")
    if path.exists() and not force:
        raise ConfigError(f"{option} {path}: exists; give --force to write over it")
    _make_dir(path.parent, option)
    return path


def output_dir(path: Path, option: str, names: Iterable[str], force: bool) -> Path:
    """Check files ``names`` can be written into directory ``path``, and create it.

    Raises:
        ConfigError: ``path`` (or a parent) is a file, or some of the files exist and ``force``
            is not given.
    """
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{option} {path}: is a file; give a directory")
    there = [n for n in names if (path / n).exists()]
    if there and not force:
        more = f" and {len(there) - 1} more" if len(there) > 1 else ""
        verb = "exists" if len(there) == 1 else "exist"
        them = "it" if len(there) == 1 else "them"
        raise ConfigError(
            f"{option} {path}: {there[0]}{more} {verb} already; give --force to write over "
            f"{them}, or choose another directory"
        )
    _make_dir(path, option)
    return path


def _make_dir(path: Path, option: str) -> None:
    for parent in (path, *path.parents):
        if parent.exists():
            if not parent.is_dir():
                raise ConfigError(f"{option}: {parent} is a file, not a directory")
            break
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"{option}: cannot create {path} ({exc.strerror or exc})") from None
