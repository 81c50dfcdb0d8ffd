"""The paper's results section as one table: every test with its groups, n and p.

Rows, in the paper's order: the four Welch tests on final-generation mean locomotion fitness
(§V), the similarity tests on initial fitness (Fig. 4) and the capped comparison (Fig. 5). A test
that cannot be computed keeps its row, with its n and "n/a".
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from lamarckctl.analysis.comparisons import (
    CappedComparison,
    MannWhitneyComparison,
    WelchComparison,
    paper_capped,
    paper_similarity,
    paper_welch,
)
from lamarckctl.analysis.tidy import AnalysisData

__all__ = [
    "SummaryRow",
    "summarize",
    "welch_row",
    "mann_whitney_row",
    "capped_row",
    "fmt",
    "fmt_p",
    "p_label",
]


@dataclass(frozen=True)
class SummaryRow:
    """One test of the summary.

    Attributes:
        section: ``fitness``, ``similarity`` or ``capped``.
        test: ``welch`` or ``mann-whitney``.
        measure: what is compared, e.g. ``final-mean-fitness`` or ``initial-fitness``.
        a: label of the first group.
        b: label of the second group.
        n_a: size of the first group (runs for Welch, offspring for Mann–Whitney).
        n_b: size of the second group.
        center_a: mean (Welch) or median (Mann–Whitney) of a; None when a is empty.
        center_b: same for b.
        statistic: t (Welch) or U of a (Mann–Whitney); None when not computable.
        df: Welch degrees of freedom (None for Mann–Whitney).
        effect: rank-biserial correlation (Mann–Whitney), None for Welch.
        p: two-sided p-value; None when not computable.
        note: why a test is n/a, or the cap of a capped comparison.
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

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able dict of the row."""
        return asdict(self)


def welch_row(c: WelchComparison) -> SummaryRow:
    """A summary row for a Welch comparison."""
    r = c.result
    return SummaryRow(
        "fitness", "welch", c.metric, c.a.label, c.b.label, r.n_a, r.n_b,
        r.mean_a, r.mean_b, r.t, r.df, None, r.p, r.reason or "",
    )  # fmt: skip


def mann_whitney_row(c: MannWhitneyComparison, section: str = "similarity") -> SummaryRow:
    """A summary row for a Mann–Whitney comparison of initial fitness."""
    r = c.result
    return SummaryRow(
        section, "mann-whitney", "initial-fitness", c.a.label, c.b.label, r.n_a, r.n_b,
        r.median_a, r.median_b, r.u, None, r.rank_biserial, r.p, r.reason or "",
    )  # fmt: skip


def capped_row(c: CappedComparison) -> SummaryRow:
    """A summary row for a capped comparison (a: the capped pure condition)."""
    r = c.result
    note = r.reason or f"capped at {fmt(c.cap)}, {c.n_dropped} dropped"
    return SummaryRow(
        "capped", "mann-whitney", "initial-fitness", f"{c.pure.label} (capped)", c.novelty.label,
        r.n_a, r.n_b, r.median_a, r.median_b, r.u, None, r.rank_biserial, r.p, note,
    )  # fmt: skip


def summarize(data: AnalysisData, metric: str = "final-mean-fitness") -> tuple[SummaryRow, ...]:
    """Every test of the paper's results section, in the paper's order."""
    rows = [welch_row(c) for c in paper_welch(data, metric)]
    rows += [mann_whitney_row(c) for c in paper_similarity(data)]
    rows += [capped_row(c) for c in paper_capped(data)]
    return tuple(rows)


def fmt(value: float | None, digits: int = 4) -> str:
    """A number for a table: ``n/a`` for None, else ``digits`` significant digits."""
    if value is None:
        return "n/a"
    return f"{value:.{digits}g}"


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
