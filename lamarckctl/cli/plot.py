"""``lamarckctl plot``: the paper's figures from an experiment's store, saved as PNG or PDF.

Each command draws one figure on a fresh matplotlib figure (Agg backend, no display needed) and
writes ``DIR/NAME.FORMAT``; ``plot all`` writes every figure. The paths written go to stdout; the
experiment drawn is named on stderr and in each file's metadata (its title).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.data import load_figure_data, note_left_out, shown_conditions
from lamarckctl.cli.options import EXPERIMENT, FORCE, SHOWN, UNFINISHED
from lamarckctl.errors import ConfigError

if TYPE_CHECKING:
    from lamarckctl.analysis.tidy import AnalysisData

app = LamarckTyper(help="The paper's figures (PNG or PDF).", no_args_is_help=True)

FORMATS = ("png", "pdf")
#: Figure size in inches: the line figures are wide, the box plots wider still.
_SIZES = {
    "fitness": (7.0, 4.5),
    "difference": (7.0, 4.5),
    "similarity": (7.0, 4.5),
    "initial": (8.0, 5.5),
    "capped": (7.5, 4.8),
}
_DESCRIPTIONS = {
    "fitness": "Mean locomotion fitness per generation per condition, 95% CI bands.",
    "difference": "Pure − combined mean fitness per generation, per inheritance.",
    "similarity": "Mean parent–offspring descriptor distance per generation.",
    "initial": "Initial fitness by similarity group, Mann–Whitney p annotated.",
    "capped": "Initial fitness of the capped pure conditions vs their novelty conditions.",
}

#: Resolutions of figure files: 600 dots per inch makes a figure of about 4800 x 3300 pixels.
MIN_DPI, MAX_DPI = 20, 600

_OUT = typer.Option(Path("."), "--output", "-o", help="Directory to write the figure into.")
_FORMAT = typer.Option("png", "--format", "-f", help="png or pdf.")


def dpi_option(default: int) -> Any:
    """``--dpi``, bounded, with its default."""
    return typer.Option(
        default,
        "--dpi",
        help=f"Resolution of PNG files in dots per inch ({MIN_DPI}..{MAX_DPI}).",
        callback=checks.bounded(MIN_DPI, MAX_DPI, "dots per inch"),
    )


_DPI = dpi_option(150)


def save_figure(
    data: AnalysisData, name: str, path: Path, dpi: int = 150, per_seed: bool = False
) -> Path:
    """Draw figure ``name`` of ``data`` and write it to ``path`` (format from the suffix).

    ``per_seed`` draws the fitness figure with one line per run instead of bands.

    Raises:
        ConfigError: the file cannot be written.
    """
    import matplotlib

    matplotlib.use("Agg")  # never needs a display
    from matplotlib.figure import Figure

    from lamarckctl.analysis.plots import FIGURES, plot_fitness

    width, height = _SIZES[name]
    if name == "initial":  # two clusters of one box per condition: wider with more of them
        width = max(width, 0.4 * (2 * len(data.conditions) + 1) + 2.0)
    fig = Figure(figsize=(width, height), layout="constrained")
    ax = fig.add_subplot()
    if name == "fitness":
        plot_fitness(ax, data, per_seed=per_seed)
    else:
        FIGURES[name](ax, data)
    try:
        fig.savefig(path, dpi=dpi, metadata={"Title": f"{name}, experiment {data.experiment}"})
    except OSError as exc:
        raise ConfigError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def save_comparison(experiments: list[AnalysisData], path: Path, dpi: int = 150) -> Path:
    """Draw the curves of several experiments on one figure (:func:`plot_experiments`).

    Raises:
        ConfigError: the file cannot be written.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from lamarckctl.analysis.plots import plot_experiments

    fig = Figure(figsize=(7.5, 4.8), layout="constrained")
    plot_experiments(fig.add_subplot(), experiments)
    names = ", ".join(d.experiment for d in experiments)
    try:
        fig.savefig(path, dpi=dpi, metadata={"Title": f"experiments, {names}"})
    except OSError as exc:
        raise ConfigError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def _plot(
    ctx: typer.Context,
    names: list[str],
    out_dir: Path,
    fmt: str,
    dpi: int,
    experiment: str | None,
    include_unfinished: bool,
    force: bool,
    conditions: list[str] | None = None,
    per_seed: bool = False,
) -> None:
    from lamarckctl.cli.console import err, out

    fmt = fmt.lower()
    if fmt not in FORMATS:
        raise ConfigError(f"--format {fmt!r} is unknown; use one of {', '.join(FORMATS)}")
    shown = shown_conditions(conditions)
    data, include_unfinished = load_figure_data(ctx, experiment, include_unfinished, shown)
    note_left_out(data, include_unfinished)
    checks.output_dir(out_dir, "--output", [f"{n}.{fmt}" for n in names], force)
    for name in names:
        path = save_figure(data, name, out_dir / f"{name}.{fmt}", dpi, per_seed)
        out.print(str(path), markup=False)
    err.print(
        f"experiment {data.experiment!r}: {len(names)} figure{'s' if len(names) != 1 else ''} "
        f"in {out_dir}",
        markup=False,
    )


def _command(name: str) -> None:
    def command(
        ctx: typer.Context,
        output: Path = _OUT,
        fmt: str = _FORMAT,
        dpi: int = _DPI,
        experiment: str | None = EXPERIMENT,
        include_unfinished: bool = UNFINISHED,
        force: bool = FORCE,
        conditions: list[str] | None = SHOWN,
    ) -> None:
        _plot(ctx, [name], output, fmt, dpi, experiment, include_unfinished, force, conditions)

    command.__doc__ = _DESCRIPTIONS[name]
    app.command(name)(command)


_PER_SEED = typer.Option(
    False,
    "--per-seed",
    help="One line per run (labelled with its seed) and the mean, instead of the mean with a "
    "95% band: clearer for a few seeds, where the band over runs is very wide.",
)


def fitness_cmd(
    ctx: typer.Context,
    output: Path = _OUT,
    fmt: str = _FORMAT,
    dpi: int = _DPI,
    experiment: str | None = EXPERIMENT,
    include_unfinished: bool = UNFINISHED,
    force: bool = FORCE,
    conditions: list[str] | None = SHOWN,
    per_seed: bool = _PER_SEED,
) -> None:
    """Mean locomotion fitness per generation per condition, 95% CI bands (or one line per run)."""
    _plot(ctx, ["fitness"], output, fmt, dpi, experiment, include_unfinished, force, conditions,
          per_seed)  # fmt: skip


for _name in _SIZES:  # in figure order
    if _name == "fitness":
        app.command("fitness")(fitness_cmd)
    else:
        _command(_name)


@app.command("all")
def all_cmd(
    ctx: typer.Context,
    output: Path = _OUT,
    fmt: str = _FORMAT,
    dpi: int = _DPI,
    experiment: str | None = EXPERIMENT,
    include_unfinished: bool = UNFINISHED,
    force: bool = FORCE,
    conditions: list[str] | None = SHOWN,
    per_seed: bool = _PER_SEED,
) -> None:
    """Every figure of the paper, one file each."""
    _plot(ctx, list(_SIZES), output, fmt, dpi, experiment, include_unfinished, force, conditions,
          per_seed)  # fmt: skip
