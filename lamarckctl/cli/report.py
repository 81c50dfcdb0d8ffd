"""``lamarckctl report``: an HTML report of an experiment, for a lab notebook.

Writes ``DIR/index.html`` and one PNG per figure next to it: runs and statuses, the summary of
every test, the figures, the experiment's config and the software versions.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.data import load_figure_data, note_left_out, shown_conditions
from lamarckctl.cli.options import EXPERIMENT, FORCE, SHOWN, UNFINISHED
from lamarckctl.cli.plot import dpi_option
from lamarckctl.errors import ConfigError


def report(
    ctx: typer.Context,
    output: Path = typer.Option(Path("report"), "--output", "-o", help="Directory to write into."),
    dpi: int = dpi_option(120),
    experiment: str | None = EXPERIMENT,
    include_unfinished: bool = UNFINISHED,
    force: bool = FORCE,
    conditions: list[str] | None = SHOWN,
) -> None:
    """Write an HTML report (index.html and figure files) of an experiment."""
    from lamarckctl.analysis.comparisons import similarity_median
    from lamarckctl.analysis.report import FIGURE_CAPTIONS, report_html
    from lamarckctl.analysis.summary import summarize
    from lamarckctl.cli.console import err, out
    from lamarckctl.cli.plot import save_figure

    data, include_unfinished = load_figure_data(
        ctx, experiment, include_unfinished, shown_conditions(conditions)
    )
    note_left_out(data, include_unfinished)
    names = ["index.html", *(f"{name}.png" for name in FIGURE_CAPTIONS)]
    checks.output_dir(output, "--output", names, force)
    figures = {}
    for name in FIGURE_CAPTIONS:
        save_figure(data, name, output / f"{name}.png", dpi)
        figures[name] = f"{name}.png"
    generated = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    page = report_html(data, summarize(data), figures, similarity_median(data), generated)
    index = output / "index.html"
    try:
        index.write_text(page, encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot write {index}: {exc.strerror or exc}") from None
    err.print(
        f"wrote {index} and {len(figures)} figures of experiment {data.experiment!r}", markup=False
    )
    out.print(str(index), markup=False)
