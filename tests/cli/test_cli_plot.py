"""``lamarckctl plot``: files written, formats, bad options."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from lamarckctl.cli.main import app

runner = CliRunner()
NAMES = ("fitness", "difference", "similarity", "initial", "capped")


def _plot(store_truth, *args):
    return runner.invoke(app, ["--db", str(store_truth.path), "plot", *args])


def test_plot_all_writes_every_figure_as_png(store_truth, tmp_path):
    res = _plot(store_truth, "all", "-o", str(tmp_path / "figs"), "--dpi", "40")
    assert res.exit_code == 0, res.output
    written = [Path(line) for line in res.stdout.split()]
    assert [p.name for p in written] == [f"{n}.png" for n in NAMES]
    for p in written:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("name", NAMES)
def test_each_figure_as_pdf(store_truth, tmp_path, name):
    res = _plot(store_truth, name, "-o", str(tmp_path), "--format", "pdf")
    assert res.exit_code == 0, res.output
    assert (tmp_path / f"{name}.pdf").read_bytes()[:5] == b"%PDF-"


def test_unknown_format_is_exit_2(store_truth, tmp_path):
    res = _plot(store_truth, "fitness", "-o", str(tmp_path), "--format", "svgz")
    assert res.exit_code == 2
    assert res.stderr.strip() == "error: --format 'svgz' is unknown; use one of png, pdf"


def test_output_that_is_a_file_is_exit_2(store_truth, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    res = _plot(store_truth, "fitness", "-o", str(f))
    assert res.exit_code == 2 and "is a file" in res.stderr


def test_plot_fitness_per_seed(store_truth, tmp_path):
    banded = _plot(store_truth, "fitness", "-o", str(tmp_path / "a"), "--dpi", "40")
    lines = _plot(store_truth, "fitness", "-o", str(tmp_path / "b"), "--dpi", "40", "--per-seed")
    assert banded.exit_code == lines.exit_code == 0, lines.output
    a, b = (
        (tmp_path / "a" / "fitness.png").read_bytes(),
        (tmp_path / "b" / "fitness.png").read_bytes(),
    )
    assert a[:4] == b[:4] == b"\x89PNG" and a != b
    res = _plot(store_truth, "difference", "-o", str(tmp_path / "c"), "--per-seed")
    assert res.exit_code == 2 and "no such option: --per-seed" in res.stderr
