"""studies/transfer/tables.py: the tables come from the files, with the known answers."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from studies.transfer import tables
from studies.transfer.campaign import COLUMNS
from studies.transfer.design import Design


def _campaign(tmp_path: Path, n_donors: int = 6, long_every: int = 3) -> Path:
    """A synthetic campaign whose answers are exact.

    Head start of the final mean: 0.02 − 0.04·D on every child; the best: 0.01 more; the
    random start: −0.05. Learning: Lamarckian = Darwinian + 0.003 exactly; the code's pair =
    Darwinian on even children, + 0.01 on odd ones. A long donor's mean is 0.002 better. The
    code pair's best is its first candidate on child 0 of every donor.
    """
    design = Design(n_donors=n_donors, long_every=long_every)
    (tmp_path / "design.json").write_text(json.dumps(design.to_json()))
    for d in range(n_donors):
        rows = []
        for j in range(4):
            dist = 0.1 * j + 0.02 * d
            zero = -0.1 + 0.01 * d
            darwin = 0.05 + 0.002 * j
            long = design.is_long(d)
            mean = zero + 0.02 - 0.04 * dist
            best = mean + 0.01
            row = dict.fromkeys(COLUMNS, "")
            row.update(
                donor=str(d), child=str(j), long=str(int(long)), operator="mutation",
                steps="1", chain="0", stratum=str(j), distance=repr(dist), tree_distance="1",
                donor_fitness=repr(0.06), initial_zero=repr(zero), initial_random=repr(zero - 0.05),
                initial_mean=repr(mean), initial_best=repr(best),
                learned_darwin=repr(darwin), learned_lamarck=repr(darwin + 0.003),
                learned_code=repr(darwin + (0.01 if j % 2 else 0.0)), code_first=repr(best),
                code_best_generation="0" if j == 0 else "3", fingerprint="k",
            )  # fmt: skip
            if long:
                row.update(
                    donor_fitness_long=repr(0.07), initial_mean_long=repr(mean + 0.002),
                    initial_best_long=repr(best), learned_lamarck_long=repr(darwin + 0.003),
                    learned_code_long=repr(darwin),
                )  # fmt: skip
            rows.append(row)
        (tmp_path / "donors").mkdir(exist_ok=True)
        with (tmp_path / "donors" / f"d{d:03d}.csv").open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=COLUMNS)
            w.writeheader()
            w.writerows(rows)
        cost = {
            "donor": d, "long": design.is_long(d), "donor_cpu_s": 20.0,
            "donor_long_cpu_s": 50.0 if design.is_long(d) else 0.0,
            "child_cpu_s": [100.0 if design.is_long(d) else 60.0] * 4, "wall_s": 300.0,
            "load_start": [2.0, 2.0, 2.0], "load_end": [3.0, 2.0, 2.0],
        }  # fmt: skip
        (tmp_path / "costs").mkdir(exist_ok=True)
        (tmp_path / "costs" / f"d{d:03d}.json").write_text(json.dumps(cost))
    return tmp_path


def _line(text: str, start: str) -> str:
    return next(line for line in text.splitlines() if line.startswith(start))


def test_the_known_effects_come_out(tmp_path):
    text = tables.render(_campaign(tmp_path))
    assert "24 child pairs from 6 donors (2 of them also learned 1000 episodes)" in text
    # The slope of the mean's head start is exactly −0.04 per unit D, 0.02 at D = 0.
    slope = _line(text.split("### Head start")[1].split("per unit D")[1], "| donor's final mean")
    assert "-0.0400 [-0.0400, -0.0400]" in slope and "+0.0200 |" in slope
    # Learning: +0.003 on every child; the code's pair + 0.005 on average.
    learned = text.split("### After learning")[1]
    assert "+0.0030 [+0.0030, +0.0030]" in _line(learned, "| text's Lamarckian − Darwinian")
    assert _line(learned, "| code's pair − Darwinian").split("|")[3].startswith(" +0.0050")
    # The random start's head start is −0.05 everywhere.
    assert "-0.0500 [-0.0500, -0.0500]" in _line(text, "| U(−1, 1) random | 24")
    # Against the random start: the best is 0.02 + 0.01 − 0.04·D − (−0.05) = 0.08 − 0.04·D.
    against = text.split("### Against a random start")[1].split("### After learning")[0]
    slope = _line(against.split("per unit D")[1], "| donor's best, mapped − U(−1, 1)")
    assert "-0.0400 [-0.0400, -0.0400]" in slope and "+0.0800 |" in slope
    # The long donor: only its 8 children, + 0.002 on the mean's start, 0 on the best's.
    budget = text.split("### The donor's longer lifetime")[1]
    assert "| 8 (2) | +0.0020 [+0.0020, +0.0020]" in _line(budget, "| initial: mapped final")
    assert "+0.0000 [+0.0000, +0.0000]" in _line(budget, "| initial: mapped best")
    # A quarter of the code pair's children keep their first candidate as their best.
    first = text.split("### The code's pair")[1]
    assert "| 0.25 [0.25, 0.25] | — |" in _line(first, "| share whose locomotion fitness")


def test_children_beat_their_donor_as_often_as_they_do(tmp_path):
    text = tables.render(_campaign(tmp_path))
    # Darwinian learned fitness 0.050..0.056 never beats the donor's 0.06; every one does
    # with the code's pair on odd children (0.062, 0.066): half.
    assert "| 0.00 [0.00, 0.00] |" in _line(text, "| learned fitness, Darwinian start")
    assert _line(text, "| learned fitness, code's pair").split("|")[2].startswith(" 0.50")


def test_bins_hold_the_children_of_their_distance(tmp_path):
    text = tables.render(_campaign(tmp_path))
    assert "| difference | D ≤ 0.15 | D 0.15–0.30 | D 0.30–0.45 | D > 0.45 |" in text
    # D = 0.1 j + 0.02 d: bin ≤ 0.15 holds j = 0 (6 donors) and j = 1 for d <= 2 (3 donors).
    bins = [line for line in text.splitlines() if line.startswith("| donor's final mean")][1]
    assert "(n 9, 6 donors)" in bins.split("|")[2]


def test_costs_and_the_projection(tmp_path):
    c = tables.costs(_campaign(tmp_path))
    assert c["total_cpu_s"] == pytest.approx(6 * 20 + 2 * 50 + 4 * 4 * 60 + 2 * 4 * 100)
    assert c["child_cpu_s"] == 60.0 and c["long_child_cpu_s"] == 100.0
    full = Design(n_donors=40, children=4, long_every=3)  # 14 long donors
    assert tables.projection(c, full) == pytest.approx(
        40 * 20 + 14 * 50 + 26 * 4 * 60 + 14 * 4 * 100
    )


def test_an_empty_campaign_is_pending_and_the_doc_block_is_replaced(tmp_path):
    assert "pending its campaign" in tables.render(tmp_path)
    doc = tmp_path / "doc.md"
    doc.write_text("a\n<!-- tables:begin -->\nold\n<!-- tables:end -->\nb\n")
    assert tables.main([str(tmp_path), "--update", str(doc)]) == 0
    assert doc.read_text().startswith("a\n<!-- tables:begin -->\nThe study is pending")
    assert doc.read_text().endswith("<!-- tables:end -->\nb\n")
    assert tables.write_block(doc, "x", "pilot") == 2


def test_the_pilot_block_shows_rows_and_costs(tmp_path):
    text = tables.render_pilot(_campaign(tmp_path, n_donors=2), Design())
    assert text.startswith("**Pilot (not results)**")
    assert "core-hours" in text and "full design (40 donors" in text


def test_a_failed_episode_is_left_out_of_the_slopes_not_turned_into_a_p_value(tmp_path):
    # A start whose episode failed is written as nan; the slopes leave that child out (as the
    # means do) instead of giving a NaN slope, and a NaN p-value is never shown as "< 0.001".
    out = _campaign(tmp_path)
    path = out / "donors" / "d000.csv"
    rows = list(csv.DictReader(path.open(newline="")))
    rows[1]["initial_random"] = "nan"
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    text = tables.render(out)
    slopes = text.split("### Head start")[1].split("per unit D")[1]
    random_row = _line(slopes, "| U(−1, 1) random")
    assert "nan" not in random_row.lower(), random_row
    assert "| U(−1, 1) random | 23" in text  # the failed child left out of the mean too
    nan = float("nan")
    assert tables._p(tables.Estimate(0.0, 0.0, 0.0, se=nan, p=nan, mde=nan, n=6, g=6)) == "—"


def test_the_findings_say_a_direction_only_where_the_interval_excludes_zero(tmp_path):
    text = tables.render(_campaign(tmp_path))
    short = text.split("### In short")[1].split("### The sample")[0]
    # Learning: the text's start is exactly +0.003 on every child, an interval of one point.
    assert "text's Lamarckian − Darwinian: +0.0030 [+0.0030, +0.0030], above 0" in short
    # The random start is −0.05 everywhere: the first candidate (0.03 − 0.04·D over zero) is
    # above it in the nearest bin and the slope is −0.04 exactly.
    assert "slope per unit D: -0.0400 [-0.0400, -0.0400], below 0" in short
    # The code's pair: +0.01 on odd children only; its share of first-candidate bests is 1/4.
    assert "a share of 0.25 [0.25, 0.25] of children" in short


def test_an_interval_that_spans_zero_is_no_direction():
    from studies.transfer.stats import Estimate

    e = Estimate(value=0.001, lo=-0.002, hi=0.004, se=0.0015, p=0.5, mde=0.0042, n=40, g=10)
    said = tables._verdict(e, "x")
    assert "above" not in said and "below" not in said
    assert "spans 0" in said and "could detect ±0.0042" in said
    assert tables._verdict(Estimate(0.01, 0.005, 0.02, 0.003, 0.01, 0.008, 40, 10), "x").endswith(
        "above 0"
    )
