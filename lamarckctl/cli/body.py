"""``lamarckctl body``: make, show, compare and export bodies."""

from __future__ import annotations

import typer

app = typer.Typer(help="Make, show, compare and export robot bodies.", no_args_is_help=True)
