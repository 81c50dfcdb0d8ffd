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
    compare: list[str] | None = typer.Option(
        None,
        "--compare",
        metavar="EXPERIMENT",
        help="Also compare with this experiment (name or id; repeatable): how the configs "
        "differ, each shared condition's final fitness (Welch), and their curves in one figure.",
        show_default=False,
    ),
) -> None:
    """Write an HTML report (index.html and figure files) of an experiment.

    With --compare, a section compares it with other experiments of the store.
    """
    from lamarckctl.analysis.comparisons import similarity_median
    from lamarckctl.analysis.report import FIGURE_CAPTIONS, report_html
    from lamarckctl.analysis.summary import across_experiments, summarize
    from lamarckctl.cli.console import err, out
    from lamarckctl.cli.plot import save_comparison, save_figure

    shown = shown_conditions(conditions)
    data, include_unfinished = load_figure_data(ctx, experiment, include_unfinished, shown)
    note_left_out(data, include_unfinished, named=bool(compare))
    others = []
    for key in dict.fromkeys(compare or []):
        other, _ = load_figure_data(ctx, key, include_unfinished, shown)
        if other.experiment == data.experiment:
            raise ConfigError(
                f"--compare {key!r} is the experiment the report is of; compare another one"
            )
        note_left_out(other, include_unfinished, named=True)
        others.append(other)
    names = ["index.html", *(f"{name}.png" for name in FIGURE_CAPTIONS)]
    if others:
        names.append("experiments.png")
    checks.output_dir(output, "--output", names, force)
    figures = {}
    for name in FIGURE_CAPTIONS:
        save_figure(data, name, output / f"{name}.png", dpi)
        figures[name] = f"{name}.png"
    if others:
        save_comparison([data, *others], output / "experiments.png", dpi)
    generated = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    page = report_html(
        data,
        summarize(data),
        figures,
        similarity_median(data),
        generated,
        others=others,
        across=across_experiments(data, others),
        compare_figure="experiments.png" if others else None,
    )
    index = output / "index.html"
    try:
        index.write_text(page, encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot write {index}: {exc.strerror or exc}") from None
    compared = f", compared with {', '.join(repr(o.experiment) for o in others)}" if others else ""
    err.print(
        f"wrote {index} and {len(figures) + bool(others)} figures of experiment "
        f"{data.experiment!r}{compared}",
        markup=False,
    )
    out.print(str(index), markup=False)
