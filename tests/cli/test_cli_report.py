"""``lamarckctl report``: the page it writes, with its figures, tables, config and versions."""

from __future__ import annotations

import shutil
import sqlite3

import pytest
from htmlpage import chromium, laid_out_widths, parse_page
from typer.testing import CliRunner

from lamarckctl.analysis.report import FIGURE_CAPTIONS
from lamarckctl.cli.main import app

runner = CliRunner()


def test_report_writes_a_page_with_every_figure(store_truth, tmp_path):
    out = tmp_path / "rep"
    res = runner.invoke(
        app, ["--db", str(store_truth.path), "report", "-o", str(out), "--dpi", "40"]
    )
    assert res.exit_code == 0, res.output
    assert res.stdout.strip() == str(out / "index.html")
    page = parse_page((out / "index.html").read_text())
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


def test_report_to_a_file_path_is_exit_2(store_truth, tmp_path):
    f = tmp_path / "x"
    f.write_text("")
    res = runner.invoke(app, ["--db", str(store_truth.path), "report", "-o", str(f)])
    assert res.exit_code == 2 and "is a file" in res.stderr


@pytest.mark.skipif(chromium() is None, reason="no Chromium on PATH (apt-get install chromium)")
def test_the_reports_tables_fit_a_1200_px_page_in_chromium(store_truth, tmp_path):
    # The paired-tests table ran off a 1200 px page: cells never wrapped, intervals included.
    out = tmp_path / "rep"
    res = runner.invoke(
        app, ["--db", str(store_truth.path), "report", "-o", str(out), "--dpi", "40"]
    )
    assert res.exit_code == 0, res.output
    widths = laid_out_widths((out / "index.html").read_text(encoding="utf-8"), out, 1200)
    assert widths["client"] == 1200
    assert widths["scroll"] <= widths["client"], widths
    assert 400 < widths["table"] <= 1200, widths  # the widest table is there, and fits


def test_report_cells_wrap_only_between_a_value_and_its_interval(store_truth, tmp_path):
    out = tmp_path / "rep"
    runner.invoke(app, ["--db", str(store_truth.path), "report", "-o", str(out), "--dpi", "40"])
    html = (out / "index.html").read_text(encoding="utf-8")
    assert '<span class="nw">[' in html  # an interval, kept whole on its own
    assert ".nw { white-space: nowrap; }" in html


def test_report_lists_each_runs_best_learned_individual(store_truth, tmp_path):
    out = tmp_path / "rep"
    runner.invoke(app, ["--db", str(store_truth.path), "report", "-o", str(out), "--dpi", "40"])
    html = (out / "index.html").read_text(encoding="utf-8")
    con = sqlite3.connect(store_truth.path)
    run, best, fitness = con.execute(
        "SELECT run_id, id, fitness FROM individual WHERE status = 'ok' AND run_id = 1 "
        "ORDER BY fitness DESC, id LIMIT 1"
    ).fetchone()
    con.close()
    assert "<th>best individual</th>" in html
    assert (
        f'<span class="nw">{best}</span></td><td class="num"><span class="nw">{fitness:.4g}' in html
    )


def _unfinished_copy(store_truth, tmp_path, committed: bool):
    """The synthetic store with no run done: every run interrupted (or not even started)."""
    path = tmp_path / "running.db"
    shutil.copy(store_truth.path, path)
    con = sqlite3.connect(path)
    if committed:
        con.execute("UPDATE run SET status = 'interrupted'")
    else:
        con.execute("UPDATE run SET status = 'created', current_generation = NULL")
    con.commit()
    con.close()
    return path


def test_report_on_a_running_experiment_shows_its_unfinished_runs_and_says_so(
    store_truth, tmp_path
):
    path = _unfinished_copy(store_truth, tmp_path, committed=True)
    out = tmp_path / "rep"
    res = runner.invoke(app, ["--db", str(path), "report", "-o", str(out), "--dpi", "40"])
    assert res.exit_code == 0, res.output
    assert "no run of experiment 'synthetic' is done yet: showing its 9 unfinished runs" in (
        res.stderr
    )
    page = parse_page((out / "index.html").read_text(encoding="utf-8"))
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "9 of the analysed runs are not done" in html
    assert page.cells.count("yes") == 9  # every run analysed, at its last generation


def test_plot_on_a_running_experiment_draws_its_unfinished_runs(store_truth, tmp_path):
    path = _unfinished_copy(store_truth, tmp_path, committed=True)
    args = ["--db", str(path), "plot", "fitness", "-o", str(tmp_path), "--dpi", "40"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "showing its 9 unfinished runs" in res.stderr
    # Without the automatic inclusion no run is analysed and the figure is empty: compare
    # with --include-unfinished, which draws the same runs.
    same = runner.invoke(app, ["--db", str(path), "plot", "fitness", "-o", str(tmp_path / "b"),
                               "--dpi", "40", "--include-unfinished"])  # fmt: skip
    assert same.exit_code == 0 and "showing its" not in same.stderr
    assert (tmp_path / "fitness.png").read_bytes() == (tmp_path / "b" / "fitness.png").read_bytes()


@pytest.mark.parametrize("command", [["plot", "fitness"], ["report"]])
def test_nothing_committed_yet_is_an_error_not_an_empty_figure(store_truth, tmp_path, command):
    path = _unfinished_copy(store_truth, tmp_path, committed=False)
    out = tmp_path / "o"
    res = runner.invoke(app, ["--db", str(path), *command, "-o", str(out)])
    assert res.exit_code == 2
    assert "experiment 'synthetic' has no committed generation yet: nothing to draw" in (res.stderr)
    assert not out.exists() or not any(out.iterdir())
