"""The paper's results section as one table: every test with its groups, n and p.

Rows, in the paper's order: the four Welch tests on final-generation mean locomotion fitness (§V),
the similarity tests on initial fitness (Fig. 4) and the capped comparison (Fig. 5); then, beyond
the paper, the paired t-test and the Wilcoxon signed-rank test of the four Welch comparisons,
pairing runs by seed, and the similarity tests with the run as the unit
(:mod:`~lamarckctl.analysis.clustered`, section ``similarity-runs``); and, when the data shows
inheritance modes beyond the paper, their comparisons
(:func:`~lamarckctl.analysis.comparisons.mode_pairs`): Welch, Mann–Whitney on initial fitness and
the paired tests (sections ``modes-fitness``, ``modes-initial``, ``modes-paired``);
:func:`across_experiments` compares each condition across experiments (section ``experiments``).
Every row has an effect size with its 95 % interval. A test that cannot be computed keeps its row,
with its n and "n/a".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from lamarckctl.analysis.clustered import RunMeansComparison, paper_similarity_by_run
from lamarckctl.analysis.comparisons import (
    CappedComparison,
    MannWhitneyComparison,
    PairedComparison,
    WelchComparison,
    mode_initial,
    mode_paired,
    mode_welch,
    paper_capped,
    paper_paired,
    paper_similarity,
    paper_welch,
    welch_test,
)
from lamarckctl.analysis.effects import Effect
from lamarckctl.analysis.tidy import AnalysisData
from lamarckctl.conditions import ALL_CONDITIONS
from lamarckctl.wording import count

__all__ = [
    "SummaryRow",
    "summarize",
    "across_experiments",
    "welch_row",
    "mann_whitney_row",
    "capped_row",
    "paired_rows",
    "run_means_row",
    "TEST_NAMES",
    "EFFECT_SYMBOLS",
    "fmt",
    "fmt_p",
    "fmt_ci",
    "fmt_effect",
    "fmt_difference",
    "p_label",
]

#: Test name → how tables name it.
TEST_NAMES: dict[str, str] = {
    "welch": "Welch t",
    "mann-whitney": "Mann–Whitney U",
    "paired-t": "paired t",
    "wilcoxon": "Wilcoxon W+",
}

#: Effect name → the symbol tables print before its value.
EFFECT_SYMBOLS: dict[str, str] = {"hedges-g": "g", "cohens-dz": "d_z", "rank-biserial": "r"}


@dataclass(frozen=True)
class SummaryRow:
    """One test of the summary.

    Attributes:
        section: ``fitness``, ``similarity``, ``capped`` or ``paired`` (the paper's, and the
            paired tests of its comparisons); ``similarity-runs`` (the similarity tests over
            runs' mean initial fitness); ``modes-fitness``, ``modes-initial`` or
            ``modes-paired`` (the modes beyond the paper); ``experiments`` (a condition of one
            experiment against the same condition of another).
        test: ``welch``, ``mann-whitney``, ``paired-t`` or ``wilcoxon``.
        measure: what is compared, e.g. ``final-mean-fitness`` or ``initial-fitness``.
        a: label of the first group.
        b: label of the second group.
        n_a: size of the first group (runs for Welch, offspring for Mann–Whitney, pairs of runs
            for the paired tests and the paired ``similarity-runs`` rows).
        n_b: size of the second group (equal to n_a for the paired tests).
        center_a: mean (t-tests) or median (rank tests) of a; None when a is empty.
        center_b: same for b.
        statistic: t (Welch, paired t), U of a (Mann–Whitney) or W+ (Wilcoxon); None when not
            computable.
        df: degrees of freedom of a t-test (None for the rank tests).
        effect: the standardized effect named by ``effect_name``: Hedges' g (Welch), d_z
            (paired t) or the rank-biserial correlation (rank tests); positive when a tends to
            be larger. None when not computable.
        p: two-sided p-value; None when not computable.
        note: why a test is n/a, the cap of a capped comparison, seeds left unpaired, zero
            differences dropped, or why an effect's interval is missing.
        effect_name: ``hedges-g``, ``cohens-dz`` or ``rank-biserial``.
        effect_low: lower end of the effect's 95 % interval; None when not computable.
        effect_high: upper end.
        difference: mean_a − mean_b (Welch) or the mean per-seed difference (paired t); None
            for the rank tests.
        difference_low: lower end of the difference's 95 % interval (Welch's, or the paired t's).
        difference_high: upper end.
    """

    section: str
    test: str
    measure: str
    a: str
    b: str
    n_a: int
    n_b: int
    center_a: float | None
    center_b: float | None
    statistic: float | None
    df: float | None
    effect: float | None
    p: float | None
    note: str = ""
    effect_name: str = ""
    effect_low: float | None = None
    effect_high: float | None = None
    difference: float | None = None
    difference_low: float | None = None
    difference_high: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able dict of the row."""
        return asdict(self)


def _note(
    reason: str | None, *extra: str, effects: tuple[Effect, ...] = (), context: str = ""
) -> str:
    """The row's note: the test's n/a reason (and ``context``), else the extras, ``context`` and
    the effects whose interval is missing."""
    if reason:
        return "; ".join(p for p in (reason, context) if p)
    parts = [e for e in (*extra, context) if e]
    parts += [
        f"{EFFECT_SYMBOLS.get(e.name, e.name)} interval n/a: {e.reason}"
        for e in effects
        if e.reason
    ]
    return "; ".join(parts)


def _effect_fields(effect: Effect, difference: Effect | None = None) -> dict[str, Any]:
    fields: dict[str, Any] = {
        "effect_name": effect.name,
        "effect_low": effect.low,
        "effect_high": effect.high,
    }
    if difference is not None:
        fields |= {
            "difference": difference.value,
            "difference_low": difference.low,
            "difference_high": difference.high,
        }
    return fields


def welch_row(c: WelchComparison, section: str = "fitness") -> SummaryRow:
    """A summary row for a Welch comparison."""
    r = c.result
    return SummaryRow(
        section, "welch", c.metric, c.a.label, c.b.label, r.n_a, r.n_b,
        r.mean_a, r.mean_b, r.t, r.df, c.effect.value, r.p,
        _note(r.reason, effects=(c.difference, c.effect)),
        **_effect_fields(c.effect, c.difference),
    )  # fmt: skip


def mann_whitney_row(c: MannWhitneyComparison, section: str = "similarity") -> SummaryRow:
    """A summary row for a Mann–Whitney comparison of initial fitness."""
    r = c.result
    return SummaryRow(
        section, "mann-whitney", "initial-fitness", c.a.label, c.b.label, r.n_a, r.n_b,
        r.median_a, r.median_b, r.u, None, r.rank_biserial, r.p,
        _note(r.reason, effects=(c.effect,)), **_effect_fields(c.effect),
    )  # fmt: skip


def capped_row(c: CappedComparison) -> SummaryRow:
    """A summary row for a capped comparison (a: the capped pure condition)."""
    r = c.result
    cap = f"capped at {fmt(c.cap)}, {c.n_dropped} dropped"
    return SummaryRow(
        "capped", "mann-whitney", "initial-fitness", f"{c.pure.label} (capped)", c.novelty.label,
        r.n_a, r.n_b, r.median_a, r.median_b, r.u, None, r.rank_biserial, r.p,
        _note(r.reason, cap, effects=(c.effect,)), **_effect_fields(c.effect),
    )  # fmt: skip


def paired_rows(c: PairedComparison, section: str = "paired") -> tuple[SummaryRow, SummaryRow]:
    """The two summary rows of a paired comparison: the paired t-test, then Wilcoxon's."""
    t, w = c.t, c.wilcoxon
    pairing = c.pairing_note
    zeros = f"{count(w.n_zero, 'zero difference')} dropped" if w.n_zero else ""
    normal = "normal approximation (tied differences)" if w.method == "normal" else ""
    t_row = SummaryRow(
        section, "paired-t", c.metric, c.a.label, c.b.label, t.n, t.n,
        t.mean_a, t.mean_b, t.t, t.df, c.effect.value, t.p,
        _note(t.reason, effects=(c.difference, c.effect), context=pairing),
        **_effect_fields(c.effect, c.difference),
    )  # fmt: skip
    w_row = SummaryRow(
        section, "wilcoxon", c.metric, c.a.label, c.b.label, w.n, w.n,
        w.median_a, w.median_b, w.w_plus, None, c.rank_effect.value, w.p,
        _note(w.reason, zeros, normal, effects=(c.rank_effect,), context=pairing),
        **_effect_fields(c.rank_effect),
    )  # fmt: skip
    return t_row, w_row


#: What a ``similarity-runs`` row compares: each run's mean initial fitness over its offspring
#: in the group.
RUN_MEANS = "initial-fitness-run-mean"


def run_means_row(c: RunMeansComparison) -> SummaryRow:
    """A summary row for a similarity comparison over runs (paired t or Welch)."""
    unit = "runs paired, one value per run and half" if c.paired else "one value per run"
    if c.t is not None:
        t = c.t
        return SummaryRow(
            "similarity-runs", "paired-t", RUN_MEANS, c.a.label, c.b.label, t.n, t.n,
            t.mean_a, t.mean_b, t.t, t.df, c.effect.value, t.p,
            _note(t.reason, unit, effects=(c.difference, c.effect)),
            **_effect_fields(c.effect, c.difference),
        )  # fmt: skip
    assert c.welch is not None
    w = c.welch
    return SummaryRow(
        "similarity-runs", "welch", RUN_MEANS, c.a.label, c.b.label, w.n_a, w.n_b,
        w.mean_a, w.mean_b, w.t, w.df, c.effect.value, w.p,
        _note(w.reason, unit, effects=(c.difference, c.effect)),
        **_effect_fields(c.effect, c.difference),
    )  # fmt: skip


def summarize(data: AnalysisData, metric: str = "final-mean-fitness") -> tuple[SummaryRow, ...]:
    """Every test of the paper's results section, in the paper's order, then the paired tests;
    then the comparisons of the modes beyond the paper that ``data`` shows."""
    rows = [welch_row(c) for c in paper_welch(data, metric)]
    rows += [mann_whitney_row(c) for c in paper_similarity(data)]
    rows += [capped_row(c) for c in paper_capped(data)]
    rows += [row for c in paper_paired(data, metric) for row in paired_rows(c)]
    rows += [run_means_row(c) for c in paper_similarity_by_run(data)]
    rows += [welch_row(c, "modes-fitness") for c in mode_welch(data, metric)]
    rows += [mann_whitney_row(c, "modes-initial") for c in mode_initial(data)]
    rows += [row for c in mode_paired(data, metric) for row in paired_rows(c, "modes-paired")]
    return tuple(rows)


def across_experiments(
    data: AnalysisData, others: Sequence[AnalysisData], metric: str = "final-mean-fitness"
) -> tuple[SummaryRow, ...]:
    """Welch's test of each condition that ``data`` and another experiment both have analysed
    runs of, ``data``'s runs against the other's (section ``experiments``).

    Groups are labelled ``EXPERIMENT:CONDITION``.
    """
    from dataclasses import replace

    rows: list[SummaryRow] = []
    for other in others:
        for cond in ALL_CONDITIONS:
            if data.series[cond].n_runs == 0 or other.series[cond].n_runs == 0:
                continue
            row = welch_row(welch_test(data, cond, cond, metric, other), "experiments")
            rows.append(
                replace(row, a=f"{data.experiment}:{row.a}", b=f"{other.experiment}:{row.b}")
            )
    return tuple(rows)


def fmt(value: float | None, digits: int = 4) -> str:
    """A number for a table: ``n/a`` for None, else ``digits`` significant digits."""
    if value is None:
        return "n/a"
    return f"{value:.{digits}g}"


def fmt_ci(low: float | None, high: float | None, digits: int = 3) -> str:
    """An interval for a table: ``[0.12, 0.5]``, or ``n/a`` when either end is missing."""
    if low is None or high is None:
        return "n/a"
    return f"[{fmt(low, digits)}, {fmt(high, digits)}]"


def fmt_effect(row: SummaryRow, digits: int = 3, symbol: bool = True) -> str:
    """A row's effect with its symbol and interval, e.g. ``g 1.39 [0.249, 2.67]``.

    With ``symbol=False`` (a column whose header names the effect): ``1.39 [0.249, 2.67]``.
    """
    name = EFFECT_SYMBOLS.get(row.effect_name, row.effect_name) if symbol else ""
    prefix = f"{name} " if name else ""
    if row.effect is None:
        return f"{prefix}n/a"
    return f"{prefix}{fmt(row.effect, digits)} {fmt_ci(row.effect_low, row.effect_high, digits)}"


def fmt_difference(row: SummaryRow, digits: int = 3) -> str:
    """A row's mean difference with its interval, e.g. ``0.311 [0.0688, 0.554]``.

    ``–`` for the rank tests, which have none; ``n/a`` where a t-test's is not computable.
    """
    if row.difference is None:
        return "–" if row.test in ("mann-whitney", "wilcoxon") else "n/a"
    return (
        f"{fmt(row.difference, digits)} {fmt_ci(row.difference_low, row.difference_high, digits)}"
    )


def fmt_p(p: float | None) -> str:
    """A p-value for a table or figure: ``n/a``, ``0.0391``, ``3.2e-07``, or ``< 1e-300``.

    SciPy returns exactly 0 when the p-value underflows double precision.
    """
    if p is None:
        return "n/a"
    if p == 0.0:
        return "< 1e-300"
    return f"{p:.3g}" if p >= 1e-3 else f"{p:.2e}"


def p_label(p: float | None) -> str:
    """``p = 0.0391``, ``p < 1e-300`` or ``p = n/a``: a p-value as a figure annotates it."""
    text = fmt_p(p)
    return f"p {text}" if text.startswith("<") else f"p = {text}"
