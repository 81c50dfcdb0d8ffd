"""studies/transfer/campaign.py: per-donor files, resume, worker count, and real rows."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from studies.transfer import campaign
from studies.transfer.campaign import COLUMNS, donor_file, read_rows, run
from studies.transfer.design import Design


def fake_rows(design: Design, d: int) -> tuple[list[dict[str, str]], dict]:
    """A stand-in for donor_rows: rows that are a function of (design, d) alone, at once."""
    rows = []
    for j in range(design.children):
        row = dict.fromkeys(COLUMNS, "")
        row.update(donor=str(d), child=str(j), distance=repr((d * 7 + j) % 5 / 10))
        rows.append(row)
    cost = {"donor": d, "long": design.is_long(d), "donor_cpu_s": 1.0, "donor_long_cpu_s": 0.0,
            "child_cpu_s": [1.0] * design.children, "wall_s": 1.0,
            "load_start": [0.0] * 3, "load_end": [0.0] * 3}  # fmt: skip
    return rows, cost


@pytest.fixture
def quick_fingerprint(monkeypatch):
    """machine.json without starting `lamarckctl fingerprint` (the key is this process's)."""
    from lamarckctl.arithmetic import current

    monkeypatch.setattr(campaign, "_fingerprint_json", lambda: {"key": current().key})


def _files(out: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted((out / "donors").glob("*.csv"))}


def test_rows_do_not_depend_on_workers_and_a_rerun_continues(tmp_path, quick_fingerprint):
    design = Design(n_donors=5, children=2, preset="test")
    one, two = tmp_path / "one", tmp_path / "two"
    assert run(design, one, workers=1, compute=fake_rows) == [0, 1, 2, 3, 4]
    # Two workers, and a campaign stopped after 2 donors then continued to 5.
    small = Design(n_donors=2, children=2, preset="test")
    assert run(small, two, workers=1, compute=fake_rows) == [0, 1]
    donor_file(two, 1).unlink()  # as if interrupted before donor 1 was written
    assert run(design, two, workers=2, compute=fake_rows) == [1, 2, 3, 4]
    assert _files(one) == _files(two)
    assert run(design, two, workers=2, compute=fake_rows) == []  # nothing left to do
    assert [r["donor"] for r in read_rows(two)] == ["0", "0", "1", "1", "2", "2", "3", "3",
                                                   "4", "4"]  # fmt: skip
    assert json.loads((two / "costs" / "d004.json").read_text())["donor"] == 4
    assert not list(two.rglob("*.part"))


def test_a_rerun_with_another_design_or_arithmetic_is_refused(tmp_path, quick_fingerprint):
    run(Design(n_donors=1, children=1, preset="test"), tmp_path, 1, compute=fake_rows)
    with pytest.raises(SystemExit, match="another design"):
        run(Design(n_donors=1, children=1, preset="test", root_seed=2), tmp_path, 1,
            compute=fake_rows)  # fmt: skip
    machine = tmp_path / "machine.json"
    machine.write_text(json.dumps({"key": "0000000000000000"}))
    with pytest.raises(SystemExit, match="arithmetic"):
        run(Design(n_donors=2, children=1, preset="test"), tmp_path, 1, compute=fake_rows)
    run(Design(n_donors=2, children=1, preset="test"), tmp_path, 1, compute=fake_rows,
        allow_mixed=True)  # fmt: skip
    assert donor_file(tmp_path, 1).exists()


def test_the_hook_runs_after_each_donor(tmp_path, quick_fingerprint):
    seen = []
    run(Design(n_donors=2, children=1, preset="test"), tmp_path, 1, compute=fake_rows,
        on_donor=lambda d, path: seen.append((d, path.exists())))  # fmt: skip
    assert seen == [(0, True), (1, True)]


def test_a_real_donor_at_the_test_preset(tmp_path):
    """One donor, one child, tiny budgets: the rows hold what the study says they hold."""
    design = Design(n_donors=1, children=1, preset="test", long_every=0)
    run(design, tmp_path, workers=1)
    (row,) = read_rows(tmp_path)
    assert list(row) == COLUMNS
    f = {k: float(v) for k, v in row.items() if k not in ("operator", "body", "fingerprint")
         and v != ""}  # fmt: skip
    assert all(math.isfinite(v) for v in f.values())
    # The code's first candidate is the mapped best, evaluated alike in and out of learning.
    assert f["code_first"] == f["initial_best"]
    # A lifetime never ends below its first candidate (locomotion fitness includes it).
    assert f["learned_darwin"] >= f["initial_zero"]
    assert f["learned_lamarck"] >= f["initial_mean"]
    assert f["learned_code"] >= f["code_first"]
    assert row["initial_mean_long"] == row["learned_code_long"] == ""
    assert row["fingerprint"] == json.loads((tmp_path / "machine.json").read_text())["key"]
    assert 0.0 <= f["mapped_share"] <= 1.0 and f["distance"] >= 0.0
    cost = json.loads((tmp_path / "costs" / "d000.json").read_text())
    assert len(cost["child_cpu_s"]) == 1 and cost["donor_cpu_s"] > 0


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_real_rows_do_not_depend_on_workers_or_on_resuming(tmp_path):
    """Two donors (one long) of two children at the test preset: inline, then on two workers
    after an interruption, byte for byte the same rows."""
    design = Design(n_donors=2, children=2, preset="test", long_every=2, long_budget=16)
    run(design, tmp_path / "a", workers=1)
    run(Design(n_donors=1, children=2, preset="test", long_every=2, long_budget=16),
        tmp_path / "b", workers=1)  # fmt: skip
    run(design, tmp_path / "b", workers=2)
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    rows = read_rows(tmp_path / "a")
    assert [r["long"] for r in rows] == ["1", "1", "0", "0"]
    assert all(r["learned_code_long"] != "" for r in rows[:2])


def test_main_parses_the_design(tmp_path, monkeypatch):
    got = {}

    def fake_run(design, out, workers, **kw):
        got.update(design=design, out=out, workers=workers)
        return []

    monkeypatch.setattr(campaign, "run", fake_run)
    assert campaign.main([str(tmp_path), "--donors", "7", "--workers", "1", "--seed", "3"]) == 0
    assert got["design"] == Design(n_donors=7, root_seed=3) and got["workers"] == 1


def test_a_long_donor_lifetime_is_the_short_one_continued():
    """The long lifetime learns on the donor's stream from the same start: its first
    generations are the short lifetime's (docs/transfer.md, "Long donors")."""
    from lamarckctl.workers.lifetime import learn_body
    from studies.transfer.campaign import settings
    from studies.transfer.design import donor_body, donor_key

    design = Design(preset="test")
    learning, episode = settings(design)
    body = donor_body(design, 0)
    short = learn_body(body, learning, episode, 1, donor_key(0)).result
    longer = learning.model_copy(update={"budget": 3 * learning.budget})
    long = learn_body(body, longer, episode, 1, donor_key(0)).result
    g = short.generations
    assert long.generations == 3 * g
    assert list(long.curve_best[:g]) == list(short.curve_best)
    assert long.fitness >= short.fitness


def test_a_child_that_fails_is_recorded_and_the_donor_goes_on(
    tmp_path, monkeypatch, quick_fingerprint
):
    real = campaign.child_row

    def flaky(design, donor, child, fingerprint):
        if child.index == 1:
            raise RuntimeError("unstable\n while settling")
        return real(design, donor, child, fingerprint)

    monkeypatch.setattr(campaign, "child_row", flaky)
    monkeypatch.setattr(campaign, "learn_donor", _quick_donor)
    run(Design(n_donors=1, children=2, preset="test", long_every=0), tmp_path, workers=1,
        compute=None)  # fmt: skip
    every = read_rows(tmp_path, failed=True)
    assert [r["failed"] for r in every] == ["", "RuntimeError: unstable while settling"]
    assert every[1]["learned_darwin"] == "" and every[1]["distance"] != ""
    assert len(read_rows(tmp_path)) == 1  # the tables' rows leave it out


def _quick_donor(design, d):
    """A donor that learned nothing: its start as its final state (no lifetime to wait for)."""
    from lamarckctl.brain.layout import BrainLayout
    from lamarckctl.learn.state import default_state
    from studies.transfer.campaign import Donor, Lifetime
    from studies.transfer.design import donor_body

    body = donor_body(design, d)
    dim = BrainLayout(body.n_hinges).n_params
    lt = Lifetime(default_state(dim, 0.5), np.zeros(dim), 0.0, 0.0)
    return Donor(d, body, lt, None, 0.0, 0.0)


def test_a_donor_without_enough_children_is_recorded_and_the_campaign_goes_on(
    tmp_path, monkeypatch, quick_fingerprint
):
    # Too few viable candidates for a donor's children is data (the donor's file, no rows, the
    # reason in its costs), like a donor that cannot be simulated: the next donor still runs.
    real = campaign.choose_children

    def short(design, d, body):
        if d == 0:
            raise ValueError("donor 0 has 1 viable candidates for 2 children")
        return real(design, d, body)

    monkeypatch.setattr(campaign, "choose_children", short)
    monkeypatch.setattr(campaign, "child_row", lambda design, dn, child, fp: _blank(dn, child, fp))
    monkeypatch.setattr(campaign, "learn_donor", _quick_donor)
    run(Design(n_donors=2, children=2, preset="test", long_every=0), tmp_path, workers=1,
        compute=None)  # fmt: skip
    assert {r["donor"] for r in read_rows(tmp_path, failed=True)} == {"1"}
    cost = json.loads((tmp_path / "costs" / "d000.json").read_text())
    assert cost["failed"].startswith("ValueError: donor 0 has 1 viable candidates")


def _blank(donor, child, fingerprint):
    row = dict.fromkeys(campaign.COLUMNS, "")
    row.update(donor=str(donor.index), child=str(child.index), distance=repr(child.distance),
               fingerprint=fingerprint)  # fmt: skip
    return row
