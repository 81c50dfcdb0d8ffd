"""studies/inheritance/tables.py: the study's tables come from its files, paired as documented."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import stats as sps

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def tables():
    from studies.inheritance import tables as module

    return module


def _write_csv(path: Path, rows: list[dict[str, object]]) -> None:
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def _runs(rng: np.random.Generator) -> list[dict[str, Any]]:
    rows = []
    for c in ["darwin,novelty", "lamarck,novelty", "lamarck-mean,novelty", "lamarck-best,novelty",
              "lamarck-gated,novelty", "lamarck-scaled,novelty", "lamarck,no-novelty",
              "lamarck-mean,no-novelty"]:  # fmt: skip
        for seed in range(1, 6):
            if c == "lamarck-best,novelty" and seed == 5:
                continue  # a seed missing in one condition is not paired
            rows.append({
                "condition": c, "seed": seed, "status": "done", "generation": 5,
                "final_mean_fitness": float(rng.normal(0.02, 0.01)),
                "final_max_fitness": float(rng.normal(0.08, 0.01)),
                "core_s": 100.0, "elapsed_s": 60.0,
            })  # fmt: skip
    return rows


def _offspring(rng: np.random.Generator) -> list[dict[str, Any]]:
    rows = []
    for c in ["lamarck,novelty", "lamarck-mean,novelty", "lamarck-best,novelty"]:
        for seed in (1, 2):
            for generation in (1, 2):
                for slot in range(4):
                    same_body = generation == 1 and not (c != "lamarck,novelty" and slot == 3)
                    initial = 0.01 * slot + (0.005 if c == "lamarck-best,novelty" else 0.0)
                    rows.append({
                        "condition": c, "seed": seed, "generation": generation, "slot": slot,
                        "origin": "mutation",
                        "genotype_hash": f"h{seed}{generation}{slot}" if same_body else f"x{c}",
                        "n_params": 10,
                        "status": "nonviable" if slot == 2 and seed == 2 else "ok",
                        "distance": 0.1 * slot, "tree_edit_distance": slot,
                        "initial_fitness": initial if generation == 1 else float(rng.normal()),
                        "fitness": float(rng.normal(0.03, 0.01)),
                        "donor_status": "ok", "donor_fitness": 0.05,
                    })  # fmt: skip
    return rows


def test_final_comparisons_pair_by_seed_and_match_scipy(tables):
    rng = np.random.default_rng(3)
    runs = [{k: str(v) for k, v in r.items()} for r in _runs(rng)]
    by = {(r["condition"], int(r["seed"])): float(r["final_mean_fitness"]) for r in runs}
    for c in tables.final_comparisons(runs):
        seeds = [s for s in range(1, 6) if (c["a"], s) in by and (c["b"], s) in by]
        a = [by[(c["a"], s)] for s in seeds]
        b = [by[(c["b"], s)] for s in seeds]
        assert c["n"] == len(seeds)
        assert c["p_t"] == pytest.approx(sps.ttest_rel(a, b).pvalue, rel=1e-12)
        d = np.subtract(a, b)
        assert c["difference"] == pytest.approx(d.mean())
        assert c["effect"] == pytest.approx(d.mean() / d.std(ddof=1), rel=1e-12)
    best = next(c for c in tables.final_comparisons(runs) if c["a"] == "lamarck-best,novelty")
    assert best["n"] == 4


def test_twins_are_generation_1_children_with_the_same_body_both_learned(tables):
    rng = np.random.default_rng(4)
    off = [{k: str(v) for k, v in r.items()} for r in _offspring(rng)]
    pairs = tables.twins(off, "lamarck-mean,novelty", "lamarck,novelty")
    # slots 0, 1 of both seeds and slot 2 of seed 1 (seed 2's slot 2 is non-viable); slot 3
    # has another body; generation 2 never pairs
    keys = sorted((a["seed"], a["slot"]) for a, _ in pairs)
    assert keys == [("1", "0"), ("1", "1"), ("1", "2"), ("2", "0"), ("2", "1")]
    assert all(a["generation"] == b["generation"] == "1" for a, b in pairs)
    rows = {(r["a"], r["b"]): r for r in tables.twin_comparisons(off)}
    mean = rows[("lamarck-mean,novelty", "lamarck,novelty")]
    assert mean["twins"] == 5 and mean["same_initial"] == 5
    assert mean["initial"]["difference"] == 0.0 and mean["initial"]["p_t"] is None
    best = rows[("lamarck-best,novelty", "lamarck,novelty")]
    assert best["initial"]["difference"] == pytest.approx(0.005)
    best_pairs = tables.twins(off, "lamarck-best,novelty", "lamarck,novelty")
    fit_a = [float(a["fitness"]) for a, _ in best_pairs]
    fit_b = [float(b["fitness"]) for _, b in best_pairs]
    assert best["fitness"]["p_t"] == pytest.approx(sps.ttest_rel(fit_a, fit_b).pvalue)


def test_render_and_update_rewrite_only_the_marked_block(tables, tmp_path):
    rng = np.random.default_rng(5)
    _write_csv(tmp_path / "runs.csv", _runs(rng))
    _write_csv(tmp_path / "offspring.csv", _offspring(rng))
    share = {"mean": 1.0, "median": 1.0, "min": 1.0, "max": 1.0}
    inherited = {
        c: {"offspring": 3, "transferred": 2, **{k: share for k in (
            "mapped_share", "mean_abs_mu", "mean_abs_mu_mapped", "sigma", "max_abs_c_minus_i",
            "initial_fitness")}}
        for c in ("lamarck,novelty", "lamarck-gated,novelty")
    }  # fmt: skip
    (tmp_path / "inherited.json").write_text(json.dumps(inherited))
    doc = tmp_path / "doc.md"
    doc.write_text(f"before\n{tables.BEGIN}\nold\n{tables.END}\nafter\n")
    none = str(tmp_path / "no-baseline.csv")
    assert tables.main([str(tmp_path), "--update", str(doc), "--baseline", none]) == 0
    text = doc.read_text()
    assert text.startswith("before\n") and text.endswith("after\n") and "\nold\n" not in text
    assert (
        "| 2: best parameters vs final mean | lamarck-best,novelty vs lamarck,novelty | 4 |" in text
    )
    assert "| lamarck-gated,novelty | 3 | 2 |" in text
    doc.write_text("no markers\n")
    assert tables.main([str(tmp_path), "--update", str(doc), "--baseline", none]) == 2
    assert doc.read_text() == "no markers\n"


def test_a_learned_twin_without_an_initial_fitness_is_left_out(tables):
    rng = np.random.default_rng(6)
    off = [{k: str(v) for k, v in r.items()} for r in _offspring(rng)]
    before = len(tables.twins(off, "lamarck-mean,novelty", "lamarck,novelty"))
    hole = next(r for r in off if r["condition"] == "lamarck,novelty" and r["generation"] == "1")
    hole["initial_fitness"] = ""  # the store's NULL (a NaN initial fitness) as the CSV writes it
    pairs = tables.twins(off, "lamarck-mean,novelty", "lamarck,novelty")
    assert len(pairs) == before - 1
    assert all(b is not hole for _, b in pairs)
    tables.twin_comparisons(off)  # and the tables do not fail on it


def test_runs_in_both_studies_are_compared_bit_for_bit_not_pooled(tables, tmp_path):
    rng = np.random.default_rng(7)
    study = _runs(rng)
    _write_csv(tmp_path / "runs.csv", study)
    lamarck_1 = next(r for r in study if r["condition"] == "lamarck,novelty" and r["seed"] == 1)
    lamarck_2 = next(r for r in study if r["condition"] == "lamarck,novelty" and r["seed"] == 2)
    baseline = [
        {**lamarck_1, "final_mean_fitness": lamarck_1["final_mean_fitness"] + 1e-3},
        lamarck_2,  # the same run, the same bits
        {**lamarck_1, "condition": "lamarck,novelty", "seed": 9},  # not a study run
    ]
    _write_csv(tmp_path / "base.csv", baseline)
    rows = tables.reproduced(tmp_path, tmp_path / "base.csv")
    assert [(r["condition"], r["seed"]) for r in rows] == [
        ("lamarck,novelty", 1),
        ("lamarck,novelty", 2),
    ]
    assert rows[0]["replication"][0] - rows[0]["study"][0] == pytest.approx(1e-3)
    assert rows[1]["replication"] == rows[1]["study"]
    text = tables.reproduced_table(rows)
    assert "| lamarck,novelty | 1 |" in text and "1.0e-03 |" in text
    assert "1 of 2 runs have the same final fitness to the bit" in text
    # never pooled: every table but the comparison is the same with and without the file
    (tmp_path / "offspring.csv").write_text("condition,seed,generation,slot,status\n")
    (tmp_path / "inherited.json").write_text("{}")
    heading = "### The replication campaign's runs"
    with_base = tables.render(tmp_path, tmp_path / "base.csv").split(heading)
    without = tables.render(tmp_path, None).split(heading)
    assert with_base[0] == without[0]
    assert "was not found" in without[1] and "was not found" not in with_base[1]


def test_comparisons_without_data_are_left_out_and_the_check_pair_is_not_a_question(tables):
    rng = np.random.default_rng(8)
    runs = [{k: str(v) for k, v in r.items()} for r in _runs(rng)]
    only_one = [r for r in runs if r["condition"] != "lamarck-gated,novelty" or r["seed"] == "1"]
    pairs = {(c["a"], c["b"]) for c in tables.final_comparisons(only_one)}
    assert ("lamarck-gated,novelty", "lamarck,novelty") not in pairs  # one seed: no test
    assert ("lamarck-scaled,novelty", "lamarck,novelty") in pairs
    off = [{k: str(v) for k, v in r.items()} for r in _offspring(rng)]
    rows = {(r["a"], r["b"]) for r in tables.twin_comparisons(off)}
    assert ("darwin,novelty", "lamarck,novelty") not in rows  # no darwin offspring
    check = [
        {**r, "condition": c}
        for r in off
        if r["condition"] == "lamarck-mean,novelty"
        for c in ("lamarck-mean,novelty", "lamarck-mean,no-novelty")
    ]
    twin_rows = tables.twin_comparisons(check)
    (row,) = [r for r in twin_rows if (r["a"], r["b"]) == tables.CHECK]
    assert row["fitness"]["difference"] == 0.0
    assert "twin comparisons" not in tables.power_text([], twin_rows)  # the check is no question
