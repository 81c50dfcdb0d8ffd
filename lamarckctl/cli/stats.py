"""``lamarckctl stats``: the paper's statistical tests on an experiment's store (SPEC §9).

Each command prints a table on stdout (or JSON with ``--json``); notes, such as a test that
cannot be computed because a group has too few runs, go to stderr. A test that cannot be computed
is not an error: its row shows its n and "n/a", and the command exits 0. An experiment without
runs is an error (exit 2).

``welch``, ``paired`` and ``mannwhitney`` compare across experiments when ``--a``/``--b`` name
one: ``EXPERIMENT:CONDITION`` (``--a test:lamarck,no-novelty --b budget16:lamarck,no-novelty``);
an operand without one is of ``--experiment``'s experiment.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import typer

from lamarckctl.cli.checks import short
from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.data import load_data, note_left_out, shown_conditions
from lamarckctl.cli.options import EXPERIMENT, JSON, SHOWN, UNFINISHED
from lamarckctl.errors import ConfigError

if TYPE_CHECKING:
    from lamarckctl.analysis.comparisons import (
        MannWhitneyComparison,
        PairedComparison,
        WelchComparison,
    )
    from lamarckctl.analysis.summary import SummaryRow
    from lamarckctl.analysis.tidy import AnalysisData

app = LamarckTyper(help="The paper's statistical tests.", no_args_is_help=True)

_METRIC_HELP = "Per-run value compared: final-mean-fitness or final-max-fitness."
_GROUP_HELP = (
    "[EXPERIMENT:]CONDITION[:more|:less], e.g. lamarck,no-novelty:more (default: all "
    "offspring); EXPERIMENT: takes the group from another experiment."
)
_A_HELP = (
    "First condition, e.g. lamarck,no-novelty; EXPERIMENT:CONDITION (test:lamarck,no-novelty) "
    "takes it from another experiment."
)
_B_HELP = "Second condition, e.g. darwin,no-novelty (or EXPERIMENT:CONDITION)."


def _operand(text: str, option: str, parse: Callable[[str, str], Any]) -> tuple[str | None, Any]:
    """``[EXPERIMENT:]CONDITION``: the experiment named (None: ``--experiment``'s) and the rest
    as ``parse`` reads it. An experiment name may hold colons: the first split whose rest
    parses is taken.

    Raises:
        ConfigError: no split of ``text`` names a condition.
    """
    try:
        return None, parse(text, option)
    except ConfigError as exc:
        first = exc
    for i, ch in enumerate(text):
        if ch == ":" and i > 0:
            try:
                return text[:i], parse(text[i + 1 :], option)
            except ConfigError:
                continue
    raise ConfigError(f"{first}; or EXPERIMENT:CONDITION for another experiment's") from None


def _load_pair(
    ctx: typer.Context,
    experiment: str | None,
    exp_a: str | None,
    exp_b: str | None,
    include_unfinished: bool,
) -> tuple[AnalysisData, AnalysisData | None]:
    """The data of ``--a``'s experiment, and of ``--b``'s when it is another experiment."""
    if exp_a is None and exp_b is None:
        return load_data(ctx, experiment, include_unfinished), None
    data_a = load_data(ctx, exp_a or experiment, include_unfinished)
    data_b = load_data(ctx, exp_b or experiment, include_unfinished)
    if data_b.experiment == data_a.experiment:
        return data_a, None
    return data_a, data_b


def _across(rows: list[SummaryRow], a: str, b: str) -> list[SummaryRow]:
    """Rows whose groups are labelled with their experiments (``test:lamarck,no-novelty``)."""
    from dataclasses import replace

    return [replace(r, a=f"{a}:{r.a}", b=f"{b}:{r.b}") for r in rows]


def _note_pair(data: AnalysisData, other: AnalysisData | None, include_unfinished: bool) -> None:
    note_left_out(data, include_unfinished, named=other is not None)
    if other is not None:
        note_left_out(other, include_unfinished, named=True)


def _pair_extra(data: AnalysisData, other: AnalysisData | None, **more: Any) -> dict[str, Any]:
    extra = _extra(data, **more)
    if other is not None:  # two experiments: "experiment" is None, "experiments" names them
        extra["experiment"] = None
        extra["experiments"] = [data.experiment, other.experiment]
        extra["runs_analysed"] += sum(r.analysed for r in other.runs)
    return extra


# (header, value of a row) for each table kind; numbers right-aligned.
Column = tuple[str, Callable[["SummaryRow"], str]]


_LEFT = ("a", "b", "test", "measure")


def _columns(kind: str) -> list[Column]:
    from lamarckctl.analysis.summary import (
        TEST_NAMES,
        fmt,
        fmt_ci,
        fmt_difference,
        fmt_effect,
        fmt_p,
    )

    groups: list[Column] = [("a", lambda r: r.a), ("b", lambda r: r.b)]
    p: Column = ("p", lambda r: fmt_p(r.p))
    difference: Column = ("a − b [95% CI]", fmt_difference)
    effect: Column = ("effect [95% CI]", fmt_effect)
    if kind == "welch":
        return [
            *groups,
            ("mean a", lambda r: fmt(r.center_a)),
            ("n(a)", lambda r: str(r.n_a)),
            ("mean b", lambda r: fmt(r.center_b)),
            ("n(b)", lambda r: str(r.n_b)),
            ("t", lambda r: fmt(r.statistic)),
            ("df", lambda r: fmt(r.df)),
            p,
            difference,
            ("g [95% CI]", lambda r: fmt_effect(r, symbol=False)),
        ]
    if kind == "mann-whitney":
        return [
            *groups,
            ("median a", lambda r: fmt(r.center_a)),
            ("n(a)", lambda r: str(r.n_a)),
            ("median b", lambda r: fmt(r.center_b)),
            ("n(b)", lambda r: str(r.n_b)),
            ("U", lambda r: fmt(r.statistic, 6)),
            ("r", lambda r: fmt(r.effect, 3)),
            ("r 95% CI", lambda r: fmt_ci(r.effect_low, r.effect_high)),
            p,
        ]
    if kind == "paired":
        return [
            ("test", lambda r: TEST_NAMES[r.test]),
            *groups,
            ("pairs", lambda r: str(r.n_a)),
            ("mean or median a", lambda r: fmt(r.center_a)),
            ("mean or median b", lambda r: fmt(r.center_b)),
            ("statistic", lambda r: fmt(r.statistic)),
            ("df", lambda r: fmt(r.df)),
            p,
            difference,
            effect,
        ]
    return [
        ("test", lambda r: TEST_NAMES[r.test]),
        ("measure", lambda r: r.measure),
        *groups,
        ("n(a)", lambda r: str(r.n_a)),
        ("n(b)", lambda r: str(r.n_b)),
        ("statistic", lambda r: fmt(r.statistic)),
        p,
        difference,
        effect,
    ]


def _print_rows(
    rows: Sequence[SummaryRow], kind: str, as_json: bool, extra: dict[str, Any], title: str
) -> None:
    """Print test rows as a table on stdout with their notes on stderr, or as JSON."""
    from lamarckctl.cli.console import err, print_json

    if as_json:
        print_json({**extra, "tests": [r.to_dict() for r in rows]})
        return
    from lamarckctl.cli.console import print_table, table

    columns = _columns(kind)
    headers = [header for header, _ in columns]
    # The title names the experiment: with several in a store, which one was tested matters.
    which = (
        f"experiments {extra['experiments'][0]!r} and {extra['experiments'][1]!r}"
        if "experiments" in extra
        else f"experiment {extra['experiment']!r}"
    )
    t = table(headers, right=[h for h in headers if h not in _LEFT], title=f"{title}; {which}")
    for r in rows:
        t.add_row(*(value(r) for _, value in columns))
    print_table(t)
    said = set()
    for r in rows:
        line = f"{'note: ' if r.p is None else ''}{r.a} vs {r.b}: {r.note}"
        if r.note and line not in said:  # the two paired tests of a comparison share notes
            said.add(line)
            err.print(line, markup=False)


def _pair(a: str | None, b: str | None) -> bool:
    """Whether a pair of groups was given; only one of the two is a usage error."""
    if (a is None) != (b is None):
        raise ConfigError("give both --a and --b, or neither for the paper's comparisons")
    return a is not None


def _select_pair(
    ctx: typer.Context,
    experiment: str | None,
    a: str | None,
    b: str | None,
    parse: Callable[[str, str], Any],
    what: str,
    include_unfinished: bool,
) -> tuple[AnalysisData, AnalysisData | None, Any, Any]:
    """The data of ``--a``/``--b`` (EXPERIMENT:X operands or plain X) and their parsed X.

    Refuses two operands that name the same thing; says which runs are unfinished.
    """
    pair = _pair(a, b)
    exp_a, x_a = _operand(a, "--a", parse) if pair and a else (None, None)
    exp_b, x_b = _operand(b, "--b", parse) if pair and b else (None, None)
    if exp_a == exp_b:
        _different(x_a, x_b, what, a)
    data, other = _load_pair(ctx, experiment, exp_a, exp_b, include_unfinished)
    if other is None:
        _different(x_a, x_b, what, a)
    _note_pair(data, other, include_unfinished)
    return data, other, x_a, x_b


def _different(a: Any, b: Any, what: str, text: str | None) -> None:
    """Refuse ``--a`` and ``--b`` naming the same condition or group: there is nothing to test."""
    if a is not None and a == b:
        raise ConfigError(f"--a and --b are the same {what} ({text}); compare two different ones")


def _extra(data: AnalysisData, **more: Any) -> dict[str, Any]:
    runs = sum(r.analysed for r in data.runs)
    return {"experiment": data.experiment, "runs_analysed": runs, **more}


@app.command("welch")
def welch_cmd(
    ctx: typer.Context,
    metric: str = typer.Option("final-mean-fitness", "--metric", "-m", help=_METRIC_HELP),
    a: str | None = typer.Option(None, "--a", help=_A_HELP),
    b: str | None = typer.Option(None, "--b", help=_B_HELP),
    as_json: bool = JSON,
    experiment: str | None = EXPERIMENT,
    include_unfinished: bool = UNFINISHED,
) -> None:
    """Welch's t-test (two-sided) of a per-run final-generation fitness between conditions.

    Without --a/--b: the paper's four comparisons, Lamarck vs Darwin without and with
    novelty, then no novelty vs novelty for each inheritance; then, for each inheritance mode
    beyond the paper with runs, the mode vs lamarck with the same objective (and its no novelty
    vs novelty when it has both).
    """
    from lamarckctl.analysis.comparisons import METRICS, mode_welch, paper_welch, welch_test
    from lamarckctl.analysis.summary import welch_row
    from lamarckctl.conditions import parse_condition

    if metric not in METRICS:
        raise ConfigError(f"--metric {metric!r} is unknown; use one of {', '.join(METRICS)}")
    data, other, cond_a, cond_b = _select_pair(
        ctx, experiment, a, b, parse_condition, "condition", include_unfinished
    )
    comps: tuple[WelchComparison, ...]
    if cond_a is not None and cond_b is not None:
        comps = (welch_test(data, cond_a, cond_b, metric, other),)
    else:
        comps = paper_welch(data, metric) + mode_welch(data, metric)
    rows = [welch_row(c) for c in comps]
    if other is not None:
        rows = _across(rows, data.experiment, other.experiment)
    title = f"Welch's t-test, two-sided, on {metric} (one value per run)"
    _print_rows(rows, "welch", as_json, _pair_extra(data, other, metric=metric), title)


@app.command("mannwhitney")
def mannwhitney_cmd(
    ctx: typer.Context,
    a: str | None = typer.Option(None, "--a", help=_GROUP_HELP),
    b: str | None = typer.Option(None, "--b", help=_GROUP_HELP),
    as_json: bool = JSON,
    experiment: str | None = EXPERIMENT,
    include_unfinished: bool = UNFINISHED,
) -> None:
    """Mann–Whitney U (two-sided) on the initial fitness of two groups of offspring.

    A group is a condition, optionally only its more similar (:more, donor distance <= the
    median) or less similar (:less) offspring. Without --a/--b: the paper's
    similarity tests, more vs less similar within each condition, then no novelty vs novelty
    within each inheritance and similarity group; then, for each inheritance mode beyond the
    paper with runs, all its offspring vs those of lamarck with the same objective. The median
    is that of the paper's four conditions' offspring (of all offspring when they have none).
    """
    from lamarckctl.analysis.comparisons import (
        mann_whitney_test,
        mode_initial,
        paper_similarity,
        parse_group,
    )
    from lamarckctl.analysis.summary import mann_whitney_row

    data, other, group_a, group_b = _select_pair(
        ctx, experiment, a, b, parse_group, "group", include_unfinished
    )
    comps: tuple[MannWhitneyComparison, ...]
    if group_a is not None and group_b is not None:
        comps = (mann_whitney_test(data, group_a, group_b, other),)
    else:
        comps = paper_similarity(data) + mode_initial(data)
    median = comps[0].median_distance if comps else None
    rows = [mann_whitney_row(c) for c in comps]
    if other is not None:
        rows = _across(rows, data.experiment, other.experiment)
    title = (
        "Mann–Whitney U, two-sided, on initial fitness "
        f"(similarity split at median distance {_num(median)}"
        f"{', pooled over both experiments' if other is not None else ''})"
    )
    extra = _pair_extra(data, other, median_distance=median)
    _print_rows(rows, "mann-whitney", as_json, extra, title)


@app.command("capped")
def capped_cmd(
    ctx: typer.Context,
    inheritance: str | None = typer.Option(
        None,
        "--inheritance",
        "-i",
        help="An inheritance, e.g. lamarck (default: darwin and lamarck, and each mode beyond the "
        "paper with runs of both objectives).",
    ),
    as_json: bool = JSON,
    experiment: str | None = EXPERIMENT,
    include_unfinished: bool = UNFINISHED,
) -> None:
    """The capped comparison: initial fitness of a pure condition vs its novelty condition.

    Offspring of the pure condition whose locomotion fitness exceeds the maximum of the
    novelty condition's offspring are dropped first (Mann–Whitney U, two-sided).
    """
    from lamarckctl.analysis.comparisons import capped_test
    from lamarckctl.analysis.summary import capped_row
    from lamarckctl.conditions import INHERITANCES

    if inheritance is not None and inheritance not in INHERITANCES:
        raise ConfigError(
            f"--inheritance {inheritance!r} is unknown; use one of {', '.join(INHERITANCES)}"
        )
    data = load_data(ctx, experiment, include_unfinished)
    note_left_out(data, include_unfinished)
    chosen = [inheritance] if inheritance else list(data.paired_inheritances)
    comps = [capped_test(data, inh) for inh in chosen]
    rows = [capped_row(c) for c in comps]
    caps = {c.pure.inheritance: {"cap": c.cap, "dropped": c.n_dropped} for c in comps}
    title = "Capped comparison: Mann–Whitney U, two-sided, on initial fitness"
    _print_rows(rows, "mann-whitney", as_json, _extra(data, caps=caps), title)


@app.command("summary")
def summary_cmd(
    ctx: typer.Context,
    as_json: bool = JSON,
    experiment: str | None = EXPERIMENT,
    include_unfinished: bool = UNFINISHED,
    conditions: list[str] | None = SHOWN,
) -> None:
    """Every test of the paper's results section in one table, with n and p.

    Then the paired tests, and the comparisons of the inheritance modes beyond the paper that
    are shown (by default every mode with runs; --conditions picks).
    """
    from lamarckctl.analysis.comparisons import similarity_median
    from lamarckctl.analysis.summary import summarize

    data = load_data(ctx, experiment, include_unfinished, shown_conditions(conditions))
    note_left_out(data, include_unfinished)
    rows = summarize(data)
    extra = _extra(data, median_distance=similarity_median(data))
    _print_rows(rows, "summary", as_json, extra, "Results")


@app.command("paired")
def paired_cmd(
    ctx: typer.Context,
    metric: str = typer.Option("final-mean-fitness", "--metric", "-m", help=_METRIC_HELP),
    a: str | None = typer.Option(None, "--a", help=_A_HELP),
    b: str | None = typer.Option(None, "--b", help=_B_HELP),
    as_json: bool = JSON,
    experiment: str | None = EXPERIMENT,
    include_unfinished: bool = UNFINISHED,
) -> None:
    """Paired t-test and Wilcoxon signed-rank test (two-sided) over seeds between conditions.

    Runs of the two conditions with the same seed share their initial population and random
    streams, so they are compared pair by pair; seeds without a run in both are left out.
    Without --a/--b: the paper's four comparisons, then those of the modes beyond the paper,
    as for welch.
    """
    from lamarckctl.analysis.comparisons import METRICS, mode_paired, paired_test, paper_paired
    from lamarckctl.analysis.summary import paired_rows
    from lamarckctl.conditions import parse_condition

    if metric not in METRICS:
        raise ConfigError(f"--metric {metric!r} is unknown; use one of {', '.join(METRICS)}")
    data, other, cond_a, cond_b = _select_pair(
        ctx, experiment, a, b, parse_condition, "condition", include_unfinished
    )
    comps: tuple[PairedComparison, ...]
    if cond_a is not None and cond_b is not None:
        comps = (paired_test(data, cond_a, cond_b, metric, other),)
    else:
        comps = paper_paired(data, metric) + mode_paired(data, metric)
    rows = [row for c in comps for row in paired_rows(c)]
    if other is not None:
        rows = _across(rows, data.experiment, other.experiment)
    pairs = [
        {"a": c.a.label, "b": c.b.label, "seeds": list(c.seeds), "only_a": list(c.only_a),
         "only_b": list(c.only_b)}
        for c in comps
    ]  # fmt: skip
    title = f"Paired tests over seeds, two-sided, on {metric} (one pair of runs per seed)"
    extra = _pair_extra(data, other, metric=metric, pairs=pairs)
    _print_rows(rows, "paired", as_json, extra, title)


@app.command("power")
def power_cmd(
    n: int | None = typer.Option(
        None, "--n", "-n", help="Runs per condition (pairs of runs with --paired)."
    ),
    effect: float | None = typer.Option(
        None, "--effect", help="Standardized effect: Cohen's d / Hedges' g (d_z with --paired)."
    ),
    paired: bool = typer.Option(False, "--paired", help="Paired t-test over seeds."),
    alpha: float = typer.Option(0.05, "--alpha", help="Two-sided significance level."),
    target: float = typer.Option(0.8, "--power", help="Power wanted, in (alpha, 1)."),
    as_json: bool = JSON,
) -> None:
    """Power of the two-sided t-test: the effect n runs detect, or the runs an effect needs.

    --n alone: the smallest effect detectable with the given power; --effect alone: the runs
    per condition needed; both: the power. Independent groups use the two-sample t-test (as the
    Welch comparisons, equal n), --paired the paired t-test over seeds; computed with the
    noncentral t distribution. Needs no store.
    """
    from lamarckctl.analysis import power as pw

    if n is None and effect is None:
        raise ConfigError(
            "give --n (runs per condition) for the detectable effect, --effect for the runs "
            "needed, or both for the power"
        )
    if not 0.0 < alpha < 1.0:
        raise ConfigError(f"--alpha must be in (0, 1), got {alpha}")
    if n is not None and n < 2:
        raise ConfigError(f"--n must be at least 2 runs, got {n}")
    if n is not None and n > pw.MAX_RUNS:
        raise ConfigError(f"--n must be at most {pw.MAX_RUNS} runs, got {short(n)}")
    if effect is not None and not (effect > 0.0 and effect < float("inf")):
        raise ConfigError(f"--effect must be a positive number such as 0.5, got {effect}")
    if (n is None or effect is None) and not alpha < target < 1.0:
        raise ConfigError(f"--power must be in (alpha, 1) = ({alpha}, 1), got {target}")
    if n is None:
        assert effect is not None
        try:
            n = pw.runs_needed(effect, paired, alpha, target)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
        solved = "n"
    elif effect is None:
        effect = pw.detectable_effect(n, paired, alpha, target)
        solved = "effect"
    else:
        solved = "power"
    achieved = pw.power(effect, n, paired, alpha)
    _print_power(
        {
            "design": "paired" if paired else "independent",
            "test": "paired t" if paired else "two-sample t",
            "effect_name": "cohens-dz" if paired else "cohens-d",
            "alpha": alpha,
            "target_power": None if solved == "power" else target,
            "n": n,
            "effect": effect,
            "power": achieved,
            "solved": solved,
        },
        as_json,
    )


def _print_power(doc: dict[str, Any], as_json: bool) -> None:
    from lamarckctl.analysis.summary import fmt
    from lamarckctl.cli.console import print_json, print_table, table

    if as_json:
        print_json(doc)
        return
    paired = doc["design"] == "paired"
    what = {
        "effect": f"smallest effect detectable with power {fmt(doc['target_power'])}",
        "n": f"runs needed for power {fmt(doc['target_power'])}",
        "power": "power",
    }[doc["solved"]]
    title = f"{doc['test']}-test, two-sided, alpha = {fmt(doc['alpha'])}: {what}"
    headers = ("design", "pairs" if paired else "n per condition",
               "effect (d_z)" if paired else "effect (d)", "power")  # fmt: skip
    t = table(headers, right=headers[1:], title=title)
    t.add_row(doc["design"], str(doc["n"]), fmt(doc["effect"]), fmt(doc["power"], 3))
    print_table(t)


def _num(value: float | None) -> str:
    from lamarckctl.analysis.summary import fmt

    return fmt(value)
