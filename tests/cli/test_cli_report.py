"""``lamarckctl report``: the page it writes, with its figures, tables, config and versions."""

from __future__ import annotations

from htmlpage import parse_page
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
