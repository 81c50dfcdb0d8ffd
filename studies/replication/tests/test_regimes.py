"""studies/replication/regimes.py: the two regimes side by side, from synthetic campaign files."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from scipy import stats as sps

from studies.replication import regimes

INDIVIDUAL = [
    "id", "run_id", "birth_generation", "slot", "genotype_hash", "status", "initial_fitness",
    "fitness", "condition", "seed",
]  # fmt: skip


def _write(path: Path, fields: list[str], rows: list[dict[str, object]]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)


def _seed(folder: Path, seed: int, experiment: str, gap: float) -> None:
    """Seed ``seed``'s export: generation-1 twins whose Lamarckian start is ``gap`` above the
    Darwinian one and whose learned fitness is 0.002 below, plus rows the twin tables must
    leave out."""
    rows: list[dict[str, object]] = []
    for objective in ("no-novelty", "novelty"):
        for inheritance in ("darwin", "lamarck"):
            lamarck = inheritance == "lamarck"
            condition = f"{inheritance},{objective}"
            base = {"condition": condition, "seed": seed, "run_id": 1}
            # generation 0 is never a twin, even with equal slot and body
            rows.append({**base, "birth_generation": 0, "slot": 0, "genotype_hash": "g0",
                         "status": "ok", "initial_fitness": 5.0, "fitness": 5.0})  # fmt: skip
            for slot in range(3):
                rows.append({
                    **base, "birth_generation": 1, "slot": slot,
                    "genotype_hash": f"b{seed}{slot}", "status": "ok",
                    "initial_fitness": -0.05 + slot * 0.01 + (gap if lamarck else 0.0),
                    "fitness": 0.03 + slot * 0.01 - (0.002 if lamarck else 0.0),
                })  # fmt: skip
            # slot 3: another body in the Lamarckian run (not a twin); slot 4: non-viable
            rows.append({**base, "birth_generation": 1, "slot": 3,
                         "genotype_hash": "L" if lamarck else "D", "status": "ok",
                         "initial_fitness": 9.0, "fitness": 9.0})  # fmt: skip
            rows.append({**base, "birth_generation": 1, "slot": 4, "genotype_hash": "n",
                         "status": "nonviable", "initial_fitness": "", "fitness": 0.0})  # fmt: skip
            # slot 5: learned, but without an initial fitness (a failed first episode)
            rows.append({**base, "birth_generation": 1, "slot": 5, "genotype_hash": f"e{seed}",
                         "status": "ok", "initial_fitness": "", "fitness": 0.01})  # fmt: skip
    for i, r in enumerate(rows):
        r["id"] = i + 1
    _write(folder / "seeds" / f"seed-{seed}" / experiment / "individual.csv", INDIVIDUAL, rows)
    # another experiment's export beside it (e.g. a pilot's), with the opposite gap: never read
    other = [{**r, "initial_fitness": -float(str(r["initial_fitness"] or 0))} for r in rows]
    _write(folder / "seeds" / f"seed-{seed}" / "a-pilot" / "individual.csv", INDIVIDUAL, other)


def _welch(a: str, b: str, diff: float, lo: float, hi: float, n: int) -> dict[str, object]:
    return {"test": "welch", "section": "fitness", "a": a, "b": b, "difference": diff,
            "difference_low": lo, "difference_high": hi, "n_a": n, "n_b": n, "p": 0.5,
            "center_a": 0.0, "center_b": 0.0}  # fmt: skip


@pytest.fixture
def folders(tmp_path: Path) -> tuple[Path, Path]:
    text, code = tmp_path / "text", tmp_path / "code"
    for seed in (1, 2, 3):
        _seed(text, seed, "replication", gap=0.0)
        _seed(code, seed, "replication-code", gap=0.01 * (1 + seed / 10))
    lnn, dnn = "lamarck,no-novelty", "darwin,no-novelty"
    (text / "summary.json").write_text(
        json.dumps({"tests": [_welch(lnn, dnn, -0.004, -0.02, 0.012, 3)]})
    )
    (code / "summary.json").write_text(
        json.dumps({"tests": [_welch(lnn, dnn, 0.03, 0.01, 0.05, 3)]})
    )
    return text, code


def test_twins_pair_generation_one_by_slot_and_body_and_cluster_by_seed(folders):
    text, code = folders
    campaigns = regimes.load(text, code)
    assert campaigns["code"].seeds == [1, 2, 3]
    t = regimes.twin_estimates(campaigns["code"].offspring, "code", "no-novelty")
    assert t is not None
    # 3 twins per seed: generation 0, the other body and the non-viable one are left out
    assert (t["twins"], t["seeds"]) == (9, 3)
    e = t["initial"]
    assert (e.n, e.g) == (9, 3)  # 9 twins, 3 clusters: the seeds
    assert e.value == pytest.approx(0.012)
    # equal twins per seed: the CR1 test is the one-sample t-test of the seeds' means
    ref = sps.ttest_1samp([0.011, 0.012, 0.013], 0.0)
    assert e.p == pytest.approx(ref.pvalue)
    ci = ref.confidence_interval()
    assert regimes.t_interval(e) == pytest.approx((ci.low, ci.high))
    assert t["learned"].value == pytest.approx(-0.002)
    assert t["better"] == 1.0
    same = regimes.twin_estimates(campaigns["text"].offspring, "text", "no-novelty")
    assert same is not None and same["initial"].value == pytest.approx(0.0)
    assert same["better"] == 0.0


def test_the_tables_put_each_regime_in_its_own_column_and_say_what_is_missing(folders, tmp_path):
    text, code = folders
    md = regimes.render(regimes.load(text, code))
    row = next(x for x in md.splitlines() if x.startswith("| lamarck,no-novelty vs darwin,no"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    # paper, then text's a − b, Welch p, paired p, then code's
    assert cells[2].startswith("-0.004 [-0.020, 0.012] (3 + 3)")
    assert cells[5].startswith("0.030 [0.010, 0.050] (3 + 3)")
    other = next(x for x in md.splitlines() if x.startswith("| lamarck,novelty vs darwin,nov"))
    assert other.count("not yet") == 2  # neither summary has that comparison
    # the words follow the intervals: the code's excludes 0, the text's does not
    short = md.split("###")[0]
    assert "**authors' code:** 3 seeds exported; final mean" in short
    assert "Lamarckian above Darwinian" in short.split("**authors' code:**")[1]
    assert "no difference shown" in short.split("**authors' code:**")[0]
    assert "the Lamarckian child starts better" in short.split("**authors' code:**")[1]
    empty = regimes.render(regimes.load(tmp_path / "none", code))
    assert "**paper text:** no seed export in yet." in empty


def test_a_seed_without_the_named_experiment_is_refused(folders, tmp_path):
    text, code = folders
    assert regimes.main([str(text), str(code), "--code-experiment", "other"]) == 2
    with pytest.raises(ValueError, match="has no other/individual.csv"):
        regimes.load(text, code, ("replication", "other"))


def test_final_fitness_counts_finished_runs_only(folders):
    text, code = folders
    rows = [
        {"condition": "darwin,no-novelty", "status": "done", "final_mean_fitness": "0.01"},
        {"condition": "darwin,no-novelty", "status": "done", "final_mean_fitness": "0.03"},
        {"condition": "darwin,no-novelty", "status": "interrupted", "final_mean_fitness": "9"},
        {"condition": "darwin,no-novelty", "status": "done", "final_mean_fitness": ""},
    ]
    _write(code / "runs.csv", list(rows[0]), rows)
    table = regimes.finals_table(regimes.load(text, code))
    row = next(x for x in table.splitlines() if x.startswith("| darwin,no-novelty"))
    assert row.endswith("| not yet | 0.020 (0.014), 2 |")


def test_novelty_sign_pools_generations_after_the_first_and_takes_medians():
    rows = [
        {"condition": "darwin,novelty", "generation": "0", "learned": "10", "negative": "10",
         "rho_novelty_combined": "-1.0", "rho_novelty_survived": ""},
        {"condition": "darwin,novelty", "generation": "1", "learned": "4", "negative": "3",
         "rho_novelty_combined": "-0.8", "rho_novelty_survived": "0.1"},
        {"condition": "darwin,novelty", "generation": "2", "learned": "6", "negative": "3",
         "rho_novelty_combined": "-0.4", "rho_novelty_survived": ""},
    ]  # fmt: skip
    s = regimes.rt.sign_summary(rows)["darwin,novelty"]
    assert s["learned"] == 10
    assert s["negative_share"] == pytest.approx(6 / 10)
    assert s["rho_combined"] == pytest.approx(-0.6)
    assert s["rho_survived"] == pytest.approx(0.1)


def test_update_rewrites_only_the_marked_block_and_refuses_a_file_without_it(folders, tmp_path):
    text, code = folders
    doc = tmp_path / "doc.md"
    doc.write_text("head\n<!-- regimes:begin -->\nSTALE\n<!-- regimes:end -->\ntail\n")
    assert regimes.main([str(text), str(code), "--update", str(doc)]) == 0
    new = doc.read_text()
    assert new.startswith("head\n<!-- regimes:begin -->\n- **paper text:**")
    assert new.endswith("<!-- regimes:end -->\ntail\n") and "STALE" not in new
    bare = tmp_path / "bare.md"
    bare.write_text("no block\n")
    assert regimes.main([str(text), str(code), "--update", str(bare)]) == 2
    assert bare.read_text() == "no block\n"
    assert regimes.main([str(tmp_path / "missing"), str(code)]) == 2


def test_no_direction_is_stated_where_the_seeds_agree_in_sign_only(tmp_path):
    # Gaps 0.002, 0.01, 0.03: every seed positive, so a bootstrap over the 3 seeds would
    # exclude 0; the t interval over seeds (p = 0.23) does not, and the words follow it.
    code = tmp_path / "code"
    for seed, gap in ((1, 0.002), (2, 0.01), (3, 0.03)):
        _seed(code, seed, "replication-code", gap=gap)
    campaigns = regimes.load(tmp_path / "none", code)
    e = regimes.twin_estimates(campaigns["code"].offspring, "code", "no-novelty")["initial"]
    assert e.lo > 0  # the bootstrap's interval
    assert e.p == pytest.approx(sps.ttest_1samp([0.002, 0.01, 0.03], 0.0).pvalue)
    assert regimes.t_interval(e)[0] < 0
    assert "no difference shown" in regimes.in_short(campaigns)


def _transfer_estimate(value: float, lo: float, hi: float, p: float) -> object:
    from studies.transfer.stats import Estimate

    return Estimate(value=value, lo=lo, hi=hi, se=0.01, p=p, mde=0.02, n=160, g=40)


def test_the_attribution_takes_each_rule_from_where_it_is_measured(folders):
    text, code = folders
    (text / "inherited.json").write_text(json.dumps({
        "lamarck,no-novelty": {"offspring": 10, "max_abs_c_minus_i": {"max": 1.2e-4}},
        "lamarck,novelty": {"offspring": 7, "max_abs_c_minus_i": {"max": 3.4e-4}},
    }))  # fmt: skip
    first = {
        "elitist": _transfer_estimate(-0.0005, -0.006, 0.006, 0.89),
        "lamarck_first": _transfer_estimate(-0.007, -0.014, -0.0001, 0.061),
        "darwin_first": _transfer_estimate(-0.06, -0.08, -0.043, 1e-7),
        "code_firsts": _transfer_estimate(0.053, 0.035, 0.074, 4e-6),
    }
    md = regimes.attribution_table(regimes.load(text, code), first)  # type: ignore[arg-type]
    rows = {r.split("|")[1].strip(): [c.strip() for c in r.strip("|").split("|")]
            for r in md.splitlines() if r.startswith("| ") and "---" not in r}  # fmt: skip

    def row(start: str) -> list[str]:
        return next(v for k, v in rows.items() if k.startswith(start))

    c = row("C not inherited")
    assert c[2] == "largest max abs(C − I): 3.40e-04" and c[5] == "17 inherited starts"
    assert row("Lamarckian first candidate: the donor's best")[4].startswith("spans 0")
    # an interval that excludes 0 beside a p above 0.05 is not called a direction
    edge = row("Lamarckian first candidate (donor's best)")[4]
    assert edge.startswith("at the edge") and "below 0" in edge
    assert row("Darwinian first candidate")[4] == "below 0"
    assert row("the code's two first candidates")[4] == "above 0"
    # every rule together: the code campaign's twins (gap 0.011–0.013 over 3 seeds) and finals
    twins = row("every rule: first candidates, Lamarckian − Darwinian (no-novelty)")
    assert twins[2].startswith("0.0120 [") and twins[4] == "above 0"
    assert twins[5] == "9 twins (3 seeds)"
    assert row("every rule: after learning, Lamarckian − Darwinian (no-novelty)")[4] == "below 0"
    final = row("every rule: final mean fitness, Lamarckian − Darwinian (no-novelty)")
    assert final[2] == "0.030 [0.010, 0.050]" and final[4] == "above 0"
    assert row("every rule: final mean fitness, Lamarckian − Darwinian (novelty)")[2] == "not yet"
    # slot 3 ends with its first candidate's fitness; the non-viable body and the one without
    # a first candidate are not counted
    kept = row("every rule: offspring whose locomotion fitness is their first candidate's")
    assert kept[2] == "3 of 12 (25%) vs 3 of 12 (25%)" and kept[5] == "3 seeds, pooled"
    # without the transfer study's rows or the campaigns' files, each row says not yet
    none = regimes.attribution_table(regimes.load(text / "x", code / "x"), None)
    assert none.count("not yet") == 1 + 4 + 2 + 2  # the campaigns' rows
    assert none.count("not given (`--transfer`)") == 4  # the transfer study's


def test_a_direction_is_stated_only_where_interval_and_test_agree():
    shows = regimes._shows
    assert shows(0.01, 0.03, 0.001) == "above 0"
    assert shows(-0.03, -0.01, None) == "below 0"
    assert shows(-0.01, 0.02, 0.4).startswith("spans 0")
    assert shows(-0.0144, -0.0001, 0.061).startswith("at the edge: the interval is below 0")
    assert shows(-0.001, 0.02, 0.03).startswith("at the edge: the interval spans 0")
    assert shows(float("nan"), float("nan"), None) == "n/a"
    assert shows(None, None) == "n/a"
    one = {"elitist": _transfer_estimate(0.02, 0.02, 0.02, float("nan"))}
    one["elitist"] = type(one["elitist"])(**{**one["elitist"].__dict__, "g": 1, "p": None})
    md = regimes.attribution_table(regimes.load(Path("none"), Path("none")), one)  # type: ignore[arg-type]
    row = next(r for r in md.splitlines() if "the donor's best instead of its final mean" in r)
    assert "one donor: no interval" in row and "above 0" not in row


def test_with_one_seed_the_attribution_gives_the_mean_and_no_interval(tmp_path):
    code = tmp_path / "code"
    _seed(code, 1, "replication-code", gap=0.02)
    lnn, dnn = "lamarck,no-novelty", "darwin,no-novelty"
    one = {**_welch(lnn, dnn, 0.03, 0.0, 0.0, 1), "difference_low": None, "difference_high": None}
    (code / "summary.json").write_text(json.dumps({"tests": [one]}))
    md = regimes.attribution_table(regimes.load(tmp_path / "text", code), None)
    twins = next(
        r for r in md.splitlines() if "first candidates, Lamarckian − Darwinian (no-n" in r
    )
    assert "| 0.0200 | n/a | one seed: no interval | 3 twins (1 seed) |" in twins
    final = next(
        r for r in md.splitlines() if "final mean fitness, Lamarckian − Darwinian (no-" in r
    )
    assert "| 0.030 | n/a | 1 + 1 runs: no interval |" in final


def test_best_fitness_before_the_penalty_adds_each_robots_own_penalty():
    def row(condition: str, status: str, fitness: str, penalty: str) -> dict[str, str]:
        return {"condition": condition, "status": status, "fitness": fitness,
                "height_penalty": penalty}  # fmt: skip

    rows = [
        row("darwin,novelty", "ok", "-0.30", "0.26"),
        row("darwin,novelty", "ok", "-0.25", "0.10"),
        row("darwin,novelty", "nonviable", "0.0", ""),
        row("lamarck,novelty", "ok", "0.5", "0.0"),
    ]
    best, before = regimes.best_fitness(rows, "darwin,novelty")
    assert best == pytest.approx(-0.25)  # the non-viable body's 0 is not a learned fitness
    assert before == pytest.approx(-0.04)  # -0.30 + 0.26, not the best's -0.25 + 0.10
    assert regimes.best_fitness(rows, "darwin,no-novelty") == (None, None)
    old = [{**r, "height_penalty": ""} for r in rows]  # an export without the column
    assert regimes.best_fitness(old, "darwin,novelty") == (pytest.approx(-0.25), None)
