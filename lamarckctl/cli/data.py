"""The data of the analysis commands (stats, plot, report, export): which experiment, which runs."""

from __future__ import annotations

from typing import TYPE_CHECKING

import typer

from lamarckctl.cli.options import db_path
from lamarckctl.wording import count

if TYPE_CHECKING:
    from lamarckctl.analysis.tidy import AnalysisData
    from lamarckctl.conditions import Condition
    from lamarckctl.config import ExperimentConfig
    from lamarckctl.store.api import Store
    from lamarckctl.store.choice import ExperimentChoice
    from lamarckctl.store.glance import Glance
    from lamarckctl.store.records import ExperimentRecord

__all__ = [
    "load_data",
    "load_figure_data",
    "experiment_of",
    "note_left_out",
    "shown_conditions",
    "read_config",
    "no_runs",
]


def shown_conditions(texts: list[str] | None) -> list[Condition] | None:
    """The conditions ``--conditions`` names (None when not given); checked before any reading.

    Raises:
        ConfigError: a text that names no condition or set.
    """
    if not texts:
        return None
    from lamarckctl.conditions import parse_conditions

    return parse_conditions(texts, "--conditions")


def load_data(
    ctx: typer.Context,
    experiment: str | None,
    include_unfinished: bool,
    conditions: list[Condition] | None = None,
) -> AnalysisData:
    """Read the tidy analysis data of one experiment from the store chosen with ``--db``.

    The experiment is chosen by the one rule (:mod:`lamarckctl.store.choice`); when the store
    had a choice, a note on stderr says which one was used and how to pick another.
    ``conditions`` (from :func:`shown_conditions`) are the ones figures and tables show.
    """
    from lamarckctl.analysis.data import load
    from lamarckctl.store.api import Store

    with Store.open(db_path(ctx), readonly=True) as store:
        exp = experiment_of(store, experiment, require_runs=True)
        read_config(ctx, exp)
        data = load(store, str(exp.id), include_unfinished=include_unfinished)
    return data if conditions is None else data.showing(conditions)


def load_figure_data(
    ctx: typer.Context,
    experiment: str | None,
    include_unfinished: bool,
    conditions: list[Condition] | None = None,
) -> tuple[AnalysisData, bool]:
    """The data of ``plot`` and ``report``: never nothing to draw without saying so.

    While no run of the experiment is done, the runs that have committed generations are
    drawn up to their last one, as with ``--include-unfinished``, and a note says so; an
    experiment with no committed generation at all is an error (an empty figure with exit 0
    would say nothing is wrong).

    Returns:
        The data, and whether unfinished runs are analysed (asked for, or because none is done).

    Raises:
        NotFoundError: no run of the experiment has a committed generation yet.
    """
    from lamarckctl.cli.console import err
    from lamarckctl.errors import NotFoundError

    data = load_data(ctx, experiment, include_unfinished, conditions)
    if not include_unfinished and not any(r.analysed for r in data.runs):
        started = [r for r in data.runs if r.generations_done >= 0]
        if started:
            data = load_data(ctx, str(data.experiment), True, conditions)
            shown = sum(r.analysed for r in data.runs)
            last = max(r.generations_done for r in started)
            err.print(
                f"note: no run of experiment {data.experiment!r} is done yet: showing its "
                f"{count(shown, 'unfinished run')} up to their last committed generation (at most "
                f"{last} of {started[0].generations_planned})",
                markup=False,
            )
            include_unfinished = True
    if not any(r.analysed for r in data.runs):
        what = "has no runs" if not data.runs else "has no committed generation yet"
        raise NotFoundError(
            f"experiment {data.experiment!r} {what}: nothing to draw; "
            "`lamarckctl inspect runs --watch` shows when generation 0 is committed"
        )
    return data, include_unfinished


def experiment_of(
    store: Store | Glance, experiment: str | None, require_runs: bool = False
) -> ExperimentRecord:
    """The experiment ``--experiment`` means (the one rule), saying on stderr which one it is.

    Args:
        store: the open store.
        experiment: ``--experiment`` (None: the default).
        require_runs: the command shows runs, so an experiment without any is an error rather
            than an empty answer.

    Raises:
        NotFoundError: no such experiment; or, with ``require_runs``, it has no runs.
    """
    from lamarckctl.cli.console import err
    from lamarckctl.store.choice import choose_experiment

    chosen = choose_experiment(store, experiment)
    if require_runs and chosen.runs == 0:
        raise no_runs(chosen)
    if chosen.note:
        err.print(chosen.note, markup=False)
    return chosen.experiment


def no_runs(chosen: ExperimentChoice) -> Exception:
    """The error for an experiment without runs: how to start one, and which one has runs."""
    from lamarckctl.errors import NotFoundError
    from lamarckctl.store.choice import quoted

    exp = chosen.experiment
    how = "named" if chosen.named else chosen.how
    message = (
        f"experiment {exp.name!r} (id {exp.id}, {how}) has no runs; start one with "
        f"`lamarckctl run -e {quoted(exp.name)} --inheritance darwin` (or --conditions all)"
    )
    with_runs = [(e, n) for e, n in chosen.others if n > 0]
    if with_runs:
        other, n = with_runs[0]
        message += (
            f", or choose {other.name!r} (id {other.id}), which has {n}, with "
            f"--experiment {quoted(other.name)}"
        )
    return NotFoundError(message)


def read_config(ctx: typer.Context, exp: ExperimentRecord) -> ExperimentConfig:
    """An experiment's stored config as it reads, even one today's rules refuse.

    Such a config is named once per command on stderr, with what it means: it is read as
    stored, and only ``run``/``resume`` refuse it.
    """
    from lamarckctl.cli.console import err
    from lamarckctl.config import read_stored_config

    stored = read_stored_config(exp.config)
    if stored.problem is not None:
        root = ctx.find_root()
        if root.obj is None:
            root.obj = {}
        said: set[int] = root.obj.setdefault("config_problems", set())
        if exp.id not in said:
            said.add(exp.id)
            err.print(
                f"note: experiment {exp.name!r} (id {exp.id}) has a stored config that today's "
                f"rules refuse ({stored.problem}); it is read as stored, but `run` and `resume` "
                "refuse it",
                markup=False,
            )
    return stored.config


def note_left_out(
    data: AnalysisData, include_unfinished: bool = False, named: bool = False
) -> None:
    """Say on stderr how many runs the analyses leave out, and why.

    Without ``--include-unfinished`` the runs left out are those not done; with it, only runs
    without a committed generation (nothing to analyse yet) are, and the note says so instead of
    suggesting the option that was given.
    """
    from lamarckctl.cli.console import err

    left = [r for r in data.runs if not r.analysed]
    if not left:
        return
    which = f"experiment {data.experiment!r}: " if named else ""
    if include_unfinished:
        err.print(
            f"note: {which}{count(len(left), 'run')} without a committed generation "
            f"{'is' if len(left) == 1 else 'are'} left out",
            markup=False,
        )
    else:
        err.print(
            f"note: {which}{count(len(left), 'run')} not done {'is' if len(left) == 1 else 'are'} "
            "left out "
            "(--include-unfinished analyses them at their last generation)",
            markup=False,
        )
