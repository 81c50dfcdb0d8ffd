"""``lamarckctl report``: the page, its figures, tables, config and versions."""

from __future__ import annotations

from html.parser import HTMLParser

from typer.testing import CliRunner

from lamarckctl.analysis.report import FIGURE_CAPTIONS, report_html
from lamarckctl.analysis.summary import summarize
from lamarckctl.cli.main import app

runner = CliRunner()


class _Page(HTMLParser):
    """Collects images, headings and table cells; checks that tags balance."""

    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.headings: list[str] = []
        self.cells: list[str] = []
        self.stack: list[str] = []
        self._capture: str | None = None

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        if tag not in self.VOID:
            self.stack.append(tag)
        if tag in ("h2", "td"):
            self._capture = tag

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"unbalanced </{tag}> after {self.stack[-3:]}"
        self.stack.pop()
        self._capture = None

    def handle_data(self, data):
        if self._capture == "h2":
            self.headings.append(data)
        elif self._capture == "td":
            self.cells.append(data)


def _parse(text: str) -> _Page:
    page = _Page()
    page.feed(text)
    assert page.stack == []
    return page


def test_report_writes_a_page_with_every_figure(store_truth, tmp_path):
    out = tmp_path / "rep"
    res = runner.invoke(
        app, ["--db", str(store_truth.path), "report", "-o", str(out), "--dpi", "40"]
    )
    assert res.exit_code == 0, res.output
    assert res.stdout.strip() == str(out / "index.html")
    page = _parse((out / "index.html").read_text())
    assert page.images == [f"{n}.png" for n in FIGURE_CAPTIONS]
    for src in page.images:
        assert (out / src).read_bytes()[:4] == b"\x89PNG"
    assert page.headings == ["Runs", "Results", "Figures", "Experiment config", "Versions"]
    # run statuses, summary rows, versions
    assert "interrupted" in page.cells and "done" in page.cells
    assert "lamarck,no-novelty (capped)" in page.cells
    assert "lamarck,no-novelty:more" in page.cells
    assert "mujoco" in page.cells and "lamarckctl" in page.cells
    assert '"generations": 2' in (out / "index.html").read_text()


def test_report_html_escapes_names(data):
    from dataclasses import replace

    tricky = replace(data, experiment="<b>x</b> & y")
    text = report_html(tricky, summarize(tricky), {"fitness": "fitness.png"})
    assert "&lt;b&gt;x&lt;/b&gt; &amp; y" in text and "<b>x</b>" not in text
    _parse(text)


def test_report_counts_statuses_per_condition(data):
    page = _parse(report_html(data, summarize(data), {}))
    # the synthetic data has 3 done runs per condition: the 'all' row says 12 done, 12 analysed
    i = page.cells.index("all")
    assert page.cells[i + 1 : i + 7] == ["12", "0", "0", "0", "0", "12"]


def test_report_to_a_file_path_is_exit_2(store_truth, tmp_path):
    f = tmp_path / "x"
    f.write_text("")
    res = runner.invoke(app, ["--db", str(store_truth.path), "report", "-o", str(f)])
    assert res.exit_code == 2 and "is a file" in res.stderr


def test_report_results_have_effects_and_the_paired_tests(data):
    rows = summarize(data)
    text = report_html(data, rows, {})
    page = _parse(text)
    for header in ("a − b [95% CI]", "g [95% CI]", "r 95% CI", "effect [95% CI]"):
        assert f"<th>{header}</th>" in text
    assert "Paired over seeds" in text
    assert page.cells.count("paired t") == 4 and page.cells.count("Wilcoxon W+") == 4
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
        "2 seed(s) only in a dropped, 2 seed(s) only in b dropped"
    )
    assert text.count(note) == 1
