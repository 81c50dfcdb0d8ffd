"""The experiment report: one self-contained HTML page (figures are files next to it).

:func:`report_html` turns tidy data, the summary rows and the figure file names into the page:
runs and their statuses, the results table, every figure with its caption, the comparison with
other experiments when asked for, the experiment's config and the software versions. It only
builds a string; ``lamarckctl report`` draws the figures and writes the files.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from collections.abc import Mapping, Sequence
from html import escape

from lamarckctl.analysis.summary import (
    TEST_NAMES,
    SummaryRow,
    fmt,
    fmt_ci,
    fmt_difference,
    fmt_effect,
    fmt_p,
)
from lamarckctl.analysis.tidy import AnalysisData
from lamarckctl.conditions import ALL_CONDITIONS, Condition

__all__ = ["FIGURE_CAPTIONS", "COMPARE_CAPTION", "report_html"]

#: Figure name → caption, in the paper's order.
FIGURE_CAPTIONS: dict[str, str] = {
    "fitness": "Mean locomotion fitness of the population per generation, averaged over runs, "
    "with 95% confidence bands (t-based, over runs). Higher is better.",
    "difference": "Pure − combined: mean locomotion fitness without novelty minus with novelty, "
    "per generation, for Darwinian and Lamarckian inheritance, with Welch 95% confidence bands. "
    "Higher means novelty costs more.",
    "similarity": "Mean descriptor distance between each offspring and its donor parent per "
    "generation (lower: more similar), averaged over runs, with 95% confidence bands.",
    "initial": "Initial fitness of the offspring (viable, learned, generation ≥ 1) in the more "
    "similar and less similar halves, split at the median donor distance of all offspring. "
    "Brackets: Mann–Whitney p of locomotion only vs novelty; legend: more vs less similar.",
    "capped": "Initial fitness with each pure condition's offspring capped: those whose "
    "locomotion fitness exceeds the maximum of the matching novelty condition are dropped. "
    "Brackets: Mann–Whitney p.",
}

_STATUSES = ("done", "running", "interrupted", "failed", "created")

_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222;
       padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h3 { font-size: 1em; font-weight: 600; }
td { white-space: nowrap; } h2 { margin-top: 1.8em; border-bottom: 1px solid
#ccc; } .meta { color: #666; } table { border-collapse: collapse; margin: 0.6em 0;
font-size: 0.9em; } th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; } th { background:
#f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; white-space:
normal; } .nw { white-space: nowrap; }
 figure { margin: 1.2em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { color: #444; font-size: 0.9em; max-width: 60em; } pre { background: #f7f7f7;
padding: 0.8em; overflow-x: auto; font-size: 0.85em; } .note { color: #666; font-size: 0.9em; }
"""


def _number(cell: str) -> str:
    """A number cell that may wrap only between a value and its interval, never inside either."""
    parts = re.split(r" (?=\[)", cell, maxsplit=1)
    return " ".join(f'<span class="nw">{escape(p)}</span>' for p in parts)


def _table(headers: Sequence[str], rows: Sequence[Sequence[str]], numeric: set[int]) -> str:
    """An HTML table; identifying cells never wrap, number cells only before an interval."""
    head = "".join(f"<th>{escape(h)}</th>" for h in headers)
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="num">{_number(c)}</td>' if i in numeric else f"<td>{escape(c)}</td>"
            for i, c in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _runs_section(data: AnalysisData) -> str:
    # The conditions shown, and any other one with runs (e.g. only unfinished ones).
    listed = list(data.conditions)
    listed += sorted({r.condition for r in data.runs} - set(listed), key=_order)
    counts = {c: Counter(r.status for r in data.runs if r.condition == c) for c in listed}
    analysed = Counter(r.condition for r in data.runs if r.analysed)
    rows = [
        [c.label, *(str(counts[c].get(s, 0)) for s in _STATUSES), str(analysed.get(c, 0))]
        for c in listed
    ]
    total = [
        "all",
        *(str(sum(counts[c].get(s, 0) for c in listed)) for s in _STATUSES),
        str(sum(analysed[c] for c in listed)),
    ]
    rows.append(total)
    summary = _table(["condition", *_STATUSES, "analysed"], rows, set(range(1, 7)))
    detail = _table(
        [
            "run",
            "condition",
            "seed",
            "status",
            "generation",
            "analysed",
            "best individual",
            "best fitness",
        ],
        [
            [
                str(r.run_id),
                r.condition.label,
                str(r.seed),
                r.status,
                f"{r.generations_done if r.generations_done >= 0 else '–'} / "
                f"{r.generations_planned}",
                "yes" if r.analysed else "no",
                "–" if r.best_individual is None else str(r.best_individual),
                "–" if r.best_fitness is None else f"{r.best_fitness:.4g}",
            ]
            for r in data.runs
        ],  # fmt: skip
        {0, 2, 6, 7},
    )
    partial = [r for r in data.runs if r.analysed and r.status != "done"]
    warning = (
        f"<p class='note'><strong>{len(partial)} of the analysed runs are not done</strong>: "
        "they are analysed up to their last committed generation, so figures and tests may "
        "change as they go on.</p>"
        if partial
        else ""
    )
    return (
        f"<h2>Runs</h2>{summary}{warning}<p class='note'>Analyses use the runs marked analysed: "
        "by default only runs that are done, each at its final generation. A run's best "
        "individual is its viable, learned one of highest locomotion fitness (a non-viable "
        "body's recorded 0 is not a fitness it reached).</p>"
        f"<details><summary>Every run ({len(data.runs)})</summary>{detail}</details>"
    )


def _order(condition: Condition) -> int:
    return ALL_CONDITIONS.index(condition)


_SECTIONS = {
    "fitness": "Final-generation fitness: Welch's t-test (two-sided, unequal variances) on each "
    "run's final mean locomotion fitness.",
    "similarity": "Initial fitness by similarity: Mann–Whitney U (two-sided) on the offspring's "
    "initial fitness.",
    "capped": "Capped comparison: Mann–Whitney U (two-sided) on initial fitness, pure offspring "
    "above the novelty condition's maximum fitness dropped.",
    "paired": "Paired over seeds (not in the paper): paired t-test and Wilcoxon signed-rank test "
    "(two-sided) on each run's final mean locomotion fitness, the runs of the two conditions "
    "with the same seed forming a pair.",
    "similarity-runs": "Initial fitness by similarity, the run as the unit (not in the paper): "
    "each run's mean initial fitness over its offspring in the group; the two halves of one "
    "condition paired by run (paired t-test), the same half of two conditions by Welch's t-test "
    "over runs. The Mann–Whitney tests above count every offspring as independent.",
    "modes-fitness": "Inheritance modes beyond the paper, final-generation fitness: Welch's "
    "t-test on each run's final mean locomotion fitness, each mode against lamarck with the same "
    "objective, and a mode without novelty against it with novelty.",
    "modes-initial": "Inheritance modes beyond the paper, initial fitness: Mann–Whitney U "
    "(two-sided) on the initial fitness of every analysed offspring, for the same pairs.",
    "modes-paired": "Inheritance modes beyond the paper, paired over seeds: paired t-test and "
    "Wilcoxon signed-rank test on each run's final mean locomotion fitness, for the same pairs.",
}


def _results_section(rows: Sequence[SummaryRow], median: float | None) -> str:
    parts = [
        "<h2>Results</h2>",
        "<p class='note'>U is that of group a; W+ is the rank sum of the positive paired "
        "differences a − b (a paired test's mean or median is over the paired runs); r is the "
        "rank-biserial correlation (positive: a tends to be larger). Groups :more / :less are "
        "split at the median donor–offspring "
        f"descriptor distance of all analysed offspring, {fmt(median)} (ties count as more "
        "similar). Effects have 95% intervals: a − b with Welch's (paired: the t) interval; "
        "Hedges' g and d_z with the noncentral-t interval; r with the Fisher-z interval.</p>",
    ]
    for section, intro in _SECTIONS.items():
        mine = [r for r in rows if r.section == section]
        if not mine:
            continue
        first = 2
        test = mine[0].test
        if section == "similarity-runs":  # paired t and Welch rows: n is pairs, or runs a + b
            first = 3
            headers = ["test", "a", "b", "pairs or runs", "mean a", "mean b", "t", "df", "p",
                       "a − b [95% CI]", "effect [95% CI]"]  # fmt: skip
            body = [
                [TEST_NAMES.get(r.test, r.test), r.a, r.b,
                 str(r.n_a) if r.test == "paired-t" else f"{r.n_a} + {r.n_b}", fmt(r.center_a),
                 fmt(r.center_b), fmt(r.statistic), fmt(r.df), fmt_p(r.p), fmt_difference(r),
                 fmt_effect(r)]
                for r in mine
            ]  # fmt: skip
        elif test == "welch":
            headers = ["a", "b", "mean a", "n(a)", "mean b", "n(b)", "t", "df", "p",
                       "a − b [95% CI]", "g [95% CI]"]  # fmt: skip
            body = [
                [r.a, r.b, fmt(r.center_a), str(r.n_a), fmt(r.center_b), str(r.n_b),
                 fmt(r.statistic), fmt(r.df), fmt_p(r.p), fmt_difference(r),
                 fmt_effect(r, symbol=False)]
                for r in mine
            ]  # fmt: skip
        elif test in ("paired-t", "wilcoxon"):
            first = 3
            headers = ["test", "a", "b", "pairs", "mean or median a", "mean or median b",
                       "statistic", "df", "p", "a − b [95% CI]", "effect [95% CI]"]  # fmt: skip
            body = [
                [TEST_NAMES.get(r.test, r.test), r.a, r.b, str(r.n_a), fmt(r.center_a),
                 fmt(r.center_b), fmt(r.statistic), fmt(r.df), fmt_p(r.p), fmt_difference(r),
                 fmt_effect(r)]
                for r in mine
            ]  # fmt: skip
        else:
            headers = ["a", "b", "median a", "n(a)", "median b", "n(b)", "U", "r", "r 95% CI", "p"]
            body = [
                [r.a, r.b, fmt(r.center_a), str(r.n_a), fmt(r.center_b), str(r.n_b),
                 fmt(r.statistic, 6), fmt(r.effect, 3), fmt_ci(r.effect_low, r.effect_high),
                 fmt_p(r.p)]
                for r in mine
            ]  # fmt: skip
        notes = "".join(
            dict.fromkeys(  # the two paired tests of a comparison share their notes
                f"<li>{escape(r.a)} vs {escape(r.b)}: {escape(r.note)}</li>" for r in mine if r.note
            )
        )
        numeric = set(range(first, len(headers)))
        parts.append(f"<h3>{escape(intro)}</h3>" + _table(headers, body, numeric))
        if notes:
            parts.append(f"<ul class='note'>{notes}</ul>")
    return "".join(parts)


def _figures_section(figures: Mapping[str, str]) -> str:
    parts = ["<h2>Figures</h2>"]
    for name, src in figures.items():
        caption = FIGURE_CAPTIONS.get(name, name)
        parts.append(
            f'<figure id="fig-{escape(name)}"><img src="{escape(src)}" alt="{escape(name)}">'
            f"<figcaption>{escape(caption)}</figcaption></figure>"
        )
    return "".join(parts)


#: The caption of the figure comparing experiments.
COMPARE_CAPTION = (
    "Mean locomotion fitness of the population per generation, averaged over runs, with 95% "
    "confidence bands, for each condition with analysed runs in this experiment and another: "
    "the condition's colour, the experiment's line style (this one solid)."
)


def _experiments_section(
    data: AnalysisData,
    others: Sequence[AnalysisData],
    rows: Sequence[SummaryRow],
    figure: str | None,
) -> str:
    """This experiment against others: how their configs differ, and each shared condition's
    final fitness compared (Welch), with the figure of their curves."""
    from lamarckctl.config import ABSENT, config_differences

    def shown(value: object) -> str:
        return "(absent)" if value is ABSENT else json.dumps(value)

    parts = ["<h2>Compared with other experiments</h2>"]
    for other in others:
        diffs = config_differences(dict(data.config), dict(other.config))
        parts.append(f"<h3>{escape(data.experiment)} vs {escape(other.experiment)}</h3>")
        if diffs:
            body = [[k, shown(a), shown(b)] for k, a, b in diffs]
            parts.append(_table(["config key", data.experiment, other.experiment], body, set()))
        else:
            parts.append("<p class='note'>The two configs are the same.</p>")
        mine = [r for r in rows if r.b.startswith(f"{other.experiment}:")]
        if not mine:
            parts.append("<p class='note'>No condition has analysed runs in both experiments.</p>")
            continue
        headers = ["a", "b", "mean a", "n a", "mean b", "n b", "t", "df", "p",
                   "a − b [95% CI]", "g [95% CI]"]  # fmt: skip
        body = [
            [r.a, r.b, fmt(r.center_a), str(r.n_a), fmt(r.center_b), str(r.n_b),
             fmt(r.statistic), fmt(r.df), fmt_p(r.p), fmt_difference(r),
             fmt_effect(r, symbol=False)]
            for r in mine
        ]  # fmt: skip
        parts.append(
            f"<p class='note'>Welch's t-test on {escape(mine[0].measure)} (one value per run), "
            "each condition against the same condition of the other experiment.</p>"
            + _table(headers, body, set(range(2, len(headers))))
        )
    if figure is not None:
        parts.append(
            f'<figure id="fig-experiments"><img src="{escape(figure)}" alt="experiments">'
            f"<figcaption>{escape(COMPARE_CAPTION)}</figcaption></figure>"
        )
    return "".join(parts)


def report_html(
    data: AnalysisData,
    rows: Sequence[SummaryRow],
    figures: Mapping[str, str],
    median_distance: float | None = None,
    generated: str = "",
    others: Sequence[AnalysisData] = (),
    across: Sequence[SummaryRow] = (),
    compare_figure: str | None = None,
) -> str:
    """The report page.

    Args:
        data: the experiment's tidy data.
        rows: the summary rows (:func:`~lamarckctl.analysis.summary.summarize`).
        figures: figure name → image path relative to the page, in display order.
        median_distance: the similarity split point, for the results note.
        generated: when the report was made (shown as given).
        others: experiments to compare this one with (a section of their own; none: no section).
        across: the rows comparing them
            (:func:`~lamarckctl.analysis.summary.across_experiments`).
        compare_figure: the image of their curves (:func:`~.plots.plot_experiments`).

    Returns:
        A complete HTML document.
    """
    versions = _table(
        ["package", "version"], [[k, v] for k, v in sorted(data.versions.items())], set()
    )
    config = escape(json.dumps(data.config, indent=2, sort_keys=True), quote=False)
    n_off = len(data.offspring)
    title = f"lamarckctl report: {escape(data.experiment)}"
    meta = f"{len(data.runs)} runs, {n_off} analysed offspring" + (
        f" · generated {escape(generated)}" if generated else ""
    )
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>{title}</title><style>{_CSS}</style></head><body>"
        f"<h1>{title}</h1><p class='meta'>{meta}</p>"
        + _runs_section(data)
        + _results_section(rows, median_distance)
        + _figures_section(figures)
        + (_experiments_section(data, others, across, compare_figure) if others else "")
        + f"<h2>Experiment config</h2><pre>{config}</pre>"
        + f"<h2>Versions</h2>{versions}"
        + "</body></html>\n"
    )
