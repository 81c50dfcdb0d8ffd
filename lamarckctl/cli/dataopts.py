"""Options shared by the analysis commands (stats, plot, report, export) and loading their data."""

from __future__ import annotations

from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:
    from lamarckctl.analysis.tidy import AnalysisData

__all__ = ["EXPERIMENT", "UNFINISHED", "JSON", "load_data", "note_left_out"]

EXPERIMENT = typer.Option(
    None,
    "--experiment",
    "-e",
    help="Experiment name or id (default: the store's only experiment, else the newest).",
)
UNFINISHED = typer.Option(
    False,
    "--include-unfinished",
    help="Also analyse runs that are not done, using their last committed generation.",
)
JSON = typer.Option(False, "--json", help="Print JSON instead of a table.")


def load_data(ctx: typer.Context, experiment: str | None, include_unfinished: bool) -> AnalysisData:
    """Read the tidy analysis data of one experiment from the store chosen with ``--db``."""
    from lamarckctl.analysis.data import load_path
    from lamarckctl.cli.main import db_path  # here, not above: main imports this module

    return load_path(db_path(ctx), experiment, include_unfinished=include_unfinished)


def note_left_out(data: AnalysisData) -> None:
    """Say on stderr how many runs the analyses leave out because they are not done."""
    from lamarckctl.cli.console import err

    left = [r for r in data.runs if not r.analysed]
    if left:
        err.print(
            f"note: {len(left)} run(s) not done are left out "
            "(--include-unfinished analyses them at their last generation)",
            markup=False,
        )
