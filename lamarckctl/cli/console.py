"""The one place that prints: data on stdout, progress and messages on stderr."""

from __future__ import annotations

import json
import sys
from typing import Any

from rich.console import Console

__all__ = ["out", "err", "print_json", "fail"]

#: Data (tables, JSON) goes to stdout. Into a file or pipe rich would assume 80 columns and
#: squeeze wide tables; there, tables print at their natural width instead.
out = Console(highlight=False, soft_wrap=True, width=None if sys.stdout.isatty() else 1000)
#: Progress, logs and messages go to stderr.
err = Console(stderr=True, highlight=False, soft_wrap=True)


def print_json(obj: Any) -> None:
    """Print ``obj`` as JSON on stdout (plain, no markup, so it always parses)."""
    sys.stdout.write(json.dumps(obj, indent=2, sort_keys=True, default=str) + "\n")
    sys.stdout.flush()


def fail(message: str, code: int = 2) -> None:
    """Print a one-line error on stderr and exit with ``code``."""
    import typer

    err.print(f"error: {message}", markup=False)
    raise typer.Exit(code)
