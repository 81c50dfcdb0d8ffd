"""Tables that fit: the identifying cells and the numbers are never cut, at 80 columns or wider.

The layout rules are checked on their own (``lamarckctl.cli.fit``), then the tables of
``inspect runs``, ``inspect best`` and ``stats`` are printed at ``COLUMNS`` = 80, 100 and 120
and read back: every line fits, no cell is ellipsised, every run id, seed and condition (or its
short form, which stderr then explains) is there whole, every number of ``--json`` is in the
text, and no interval is broken inside its brackets.
"""

from __future__ import annotations

import json
import re

import pytest
from typer.testing import CliRunner

from lamarckctl.cli.fit import fit, short_condition
from lamarckctl.cli.main import app

runner = CliRunner()
WIDTHS = (80, 100, 120)


def _invoke(store, width, *args):
    res = runner.invoke(app, ["--db", str(store), *args], env={"COLUMNS": str(width)})
    assert res.exit_code == 0, res.output
    return res


def _fits(text: str, width: int) -> None:
    assert "…" not in text
    for line in text.splitlines():
        assert len(line.rstrip()) <= width, line


# -- the layout rules ---------------------------------------------------------------------------
HEADERS = ("run", "condition", "note", "effect")
ROWS = [
    ("1", "lamarck,no-novelty", "a long free text that may wrap", "-0.00333 [-0.0784, 0.0718]"),
    ("22", "darwin,novelty", "short", "0.5 [0.1, 0.9]"),
]
KEPT = (True, True, False, True)


def test_a_table_that_fits_is_left_as_it_is():
    layout = fit(HEADERS, ROWS, 200, KEPT)
    assert layout.rows == tuple(ROWS) and not layout.shortened
    assert layout.widths == (3, 18, 30, 26)


def test_free_text_wraps_first_then_intervals_go_below_their_value():
    # 3 + 18 + 26 + gaps (6) leave 7 for the note: it wraps, nothing else changes.
    layout = fit(HEADERS, ROWS, 60, KEPT)
    assert layout.widths is not None and layout.widths[:2] == (3, 18) and layout.widths[3] == 26
    assert layout.widths[2] == 60 - 6 - 3 - 18 - 26
    assert layout.rows == tuple(ROWS)
    # Narrower: the intervals of the column go on a line of their own, in every row.
    layout = fit(HEADERS, ROWS, 50, KEPT)
    assert layout.widths is not None and sum(layout.widths) + 6 <= 50
    assert [r[3] for r in layout.rows] == ["-0.00333\n[-0.0784, 0.0718]", "0.5\n[0.1, 0.9]"]
    assert [r[1] for r in layout.rows] == ["lamarck,no-novelty", "darwin,novelty"]


def test_conditions_shorten_before_the_table_turns_into_records():
    layout = fit(HEADERS, ROWS, 42, KEPT)
    assert layout.shortened
    assert [r[1] for r in layout.rows] == ["lamarck", "darwin+nov"]
    records = fit(HEADERS, ROWS, 20, KEPT)
    assert records.widths is None and records.rows == tuple(ROWS)


def test_short_condition_spellings():
    assert short_condition("darwin,no-novelty") == "darwin"
    assert short_condition("lamarck-scaled,novelty") == "lamarck-scaled+nov"
    assert short_condition("lamarck,no-novelty:more") == "lamarck:more"
    assert short_condition("darwin,no-novelty (capped)") == "darwin (capped)"


# -- the commands' tables ------------------------------------------------------------------------
def _condition_in(line: str, label: str, shortened: bool) -> bool:
    if re.search(rf"(?<![\w,+-]){re.escape(label)}(?![\w,+-])", line):
        return True
    return shortened and bool(
        re.search(rf"(?<![\w,+-]){re.escape(short_condition(label))}(?![\w,+-])", line)
    )


@pytest.mark.parametrize("width", WIDTHS)
def test_inspect_runs_keeps_run_condition_and_seed_whole(store_truth, width):
    res = _invoke(store_truth.path, width, "inspect", "runs")
    _fits(res.stdout, width)
    shortened = "conditions shortened to fit" in res.stderr
    rows = json.loads(_invoke(store_truth.path, width, "inspect", "runs", "--json").stdout)
    lines = res.stdout.splitlines()
    for row in rows:
        # In the table its row starts with the run id; as records, its heading names it.
        mine = [ln for ln in lines if re.match(rf"\s*(run )?{row['run']}\b", ln)]
        assert len(mine) == 1, (row["run"], res.stdout)
        line = mine[0]
        assert _condition_in(line, row["condition"], shortened), line
        assert re.search(rf"(?<![\d.]){row['seed']}(?![\d.])", line), line
        for key in ("best_fitness", "mean_fitness"):
            assert f"{row[key]:.4g}" in res.stdout


@pytest.mark.parametrize("width", WIDTHS)
def test_inspect_best_keeps_its_numbers_whole(store_truth, width):
    res = _invoke(store_truth.path, width, "inspect", "best")
    _fits(res.stdout, width)
    for row in json.loads(_invoke(store_truth.path, width, "inspect", "best", "--json").stdout):
        assert f"{row['fitness']:.4g}" in res.stdout
        assert re.search(rf"(?<!\d){row['individual']}(?!\d)", res.stdout)


@pytest.mark.parametrize("command", ["welch", "summary", "mannwhitney", "paired"])
@pytest.mark.parametrize("width", WIDTHS)
def test_stats_tables_fit_with_whole_conditions_numbers_and_intervals(store_truth, width, command):
    from lamarckctl.analysis.summary import fmt, fmt_p

    res = _invoke(store_truth.path, width, "stats", command)
    _fits(res.stdout, width)
    # An interval is never broken inside its brackets.
    assert not re.search(r"\[[^\]]*\n", res.stdout), res.stdout
    shortened = "conditions shortened to fit" in res.stderr
    doc = json.loads(_invoke(store_truth.path, width, "stats", command, "--json").stdout)
    for test in doc["tests"]:
        for side in ("a", "b"):
            assert any(_condition_in(ln, test[side], shortened) for ln in res.stdout.splitlines())
        assert fmt_p(test["p"]) in res.stdout
        if command == "welch":
            assert fmt(test["center_a"]) in res.stdout and fmt(test["statistic"]) in res.stdout


def test_stats_welch_at_120_columns_is_a_table_not_records(store_truth):
    # The case of the issue: at 120 columns the conditions were cut (``lamarck,no-n…``).
    res = _invoke(store_truth.path, 120, "stats", "welch")
    assert "─" in res.stdout  # the rule under a table's header
    rows = [ln for ln in res.stdout.splitlines() if re.match(r"(lamarck|darwin)\S* ", ln)]
    assert len(rows) == 4


def test_into_a_pipe_tables_keep_their_natural_width(store_truth):
    res = runner.invoke(app, ["--db", str(store_truth.path), "stats", "welch"], env={"COLUMNS": ""})
    assert res.exit_code == 0
    assert "lamarck,no-novelty" in res.stdout and "conditions shortened" not in res.stderr
    assert any(len(line) > 120 for line in res.stdout.splitlines())
