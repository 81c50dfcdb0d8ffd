"""The report page (lamarckctl.analysis.report): its tables, escaping and notes."""

from __future__ import annotations

from htmlpage import parse_page

from lamarckctl.analysis.report import report_html
from lamarckctl.analysis.summary import summarize


def test_report_html_escapes_names(data):
    from dataclasses import replace

    tricky = replace(data, experiment="<b>x</b> & y")
    text = report_html(tricky, summarize(tricky), {"fitness": "fitness.png"})
    assert "&lt;b&gt;x&lt;/b&gt; &amp; y" in text and "<b>x</b>" not in text
    parse_page(text)


def test_report_counts_statuses_per_condition(data):
    page = parse_page(report_html(data, summarize(data), {}))
    # the synthetic data has 3 done runs per condition: the 'all' row says 12 done, 12 analysed
    i = page.cells.index("all")
    assert page.cells[i + 1 : i + 7] == ["12", "0", "0", "0", "0", "12"]


def test_report_results_have_effects_and_the_paired_tests(data):
    rows = summarize(data)
    text = report_html(data, rows, {})
    page = parse_page(text)
    for header in ("a − b [95% CI]", "g [95% CI]", "r 95% CI", "effect [95% CI]"):
        assert f"<th>{header}</th>" in text
    assert "Paired over seeds" in text
    # 4 paired t over seeds, then 4 over runs (the halves of each condition) and 4 Welch
    assert page.cells.count("paired t") == 8 and page.cells.count("Wilcoxon W+") == 4
    assert "the run as the unit" in text and page.cells.count("Welch t") == 4
    over_runs = [r for r in rows if r.section == "similarity-runs" and r.test == "welch"]
    assert f"{over_runs[0].n_a} + {over_runs[0].n_b}" in page.cells
    welch_row = rows[0]
    g = f"{welch_row.effect:.3g} [{welch_row.effect_low:.3g}, {welch_row.effect_high:.3g}]"
    assert g in page.cells


def test_report_lists_a_note_the_two_paired_tests_share_once(data):
    from dataclasses import replace

    # lamarck,no-novelty's runs get seeds 100, 998, 999: one pair with each other condition
    seeds = iter((100, 998, 999))
    runs = tuple(
        replace(r, seed=next(seeds)) if r.condition.label == "lamarck,no-novelty" else r
        for r in data.runs
    )
    moved = replace(data, runs=runs)
    text = report_html(moved, summarize(moved), {})
    note = (
        "lamarck,no-novelty vs darwin,no-novelty: needs at least 2 pairs, got 1; "
        "2 seeds only in a dropped, 2 seeds only in b dropped"
    )
    assert text.count(note) == 1
