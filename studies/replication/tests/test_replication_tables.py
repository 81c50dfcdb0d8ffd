"""studies/replication/tables.py: the similarity table shows the tests over runs when the
summary has them, and says what the pooled test assumes."""

from __future__ import annotations

from studies.replication import tables

A, B = "lamarck,no-novelty:more", "lamarck,no-novelty:less"


def _mw() -> dict[str, object]:
    return {"section": "similarity", "test": "mann-whitney", "a": A, "b": B, "center_a": 0.1,
            "center_b": 0.05, "n_a": 40, "n_b": 38, "p": 0.004, "effect": 0.3,
            "effect_low": 0.1, "effect_high": 0.5}  # fmt: skip


def _runs() -> dict[str, object]:
    return {"section": "similarity-runs", "test": "paired-t", "a": A, "b": B, "n_a": 5,
            "n_b": 5, "p": 0.21, "difference": 0.012, "difference_low": -0.009,
            "difference_high": 0.033}  # fmt: skip


def test_pooled_only_summaries_keep_the_old_table_and_say_what_it_assumes():
    text = tables.similarity_table({"tests": [_mw()], "runs_analysed": 20, "median_distance": 0.2})
    assert "by run" not in text.splitlines()[0]
    assert "overstate the evidence (a test clustered by run" in text


def test_the_tests_over_runs_stand_beside_the_pooled_one():
    summary = {"tests": [_mw(), _runs()], "runs_analysed": 20, "median_distance": 0.2}
    lines = tables.similarity_table(summary).splitlines()
    assert lines[0].endswith("| by run: a − b [95 % CI] | by run: p |")
    row = next(x for x in lines if x.startswith(f"| {A} vs {B}"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[-2:] == ["0.012 [-0.009, 0.033] (5 pairs)", "0.210"]
    assert cells[5] == "0.004"  # the pooled p stays where it was
    assert "take the run as the unit" in lines[-1] and "5 runs each" in lines[-1]


def test_the_capped_note_says_no_test_over_runs_is_computed_for_it():
    capped = {"section": "capped", "test": "mann-whitney", "a": "darwin,no-novelty (capped)",
              "b": "darwin,novelty", "center_a": 0.0, "center_b": 0.0, "n_a": 9, "n_b": 9,
              "p": 0.5, "effect": 0.0, "note": "capped at 0.1, 0 dropped"}  # fmt: skip
    old = tables.capped_table({"tests": [capped], "runs_analysed": 20})
    new = tables.capped_table({"tests": [capped, _runs()], "runs_analysed": 20})
    assert "per-offspring rows are not in these files" in old
    assert "no test over runs is computed for the capped comparison" in new
    assert "5 runs per condition" in new
    # where the cap drops someone, the note is a paragraph of its own after the table
    dropped = {**capped, "note": "capped at 0.1, 2 dropped"}
    lines = tables.capped_table({"tests": [dropped], "runs_analysed": 20}).splitlines()
    assert lines[-2] == "" and lines[-1].startswith("Mann–Whitney treats")
    assert "drops nobody" not in lines[-1]


def test_same_bits_compares_the_rows_as_written():
    row = {"condition": "darwin,no-novelty", "seed": "1", "status": "done",
           "final_mean_fitness": "0.014976402160350831", "final_max_fitness": "0.0375"}  # fmt: skip
    other = {**row, "seed": "2"}
    near = {**other, "final_mean_fitness": "0.014976402160350832"}  # the last digit differs
    text = tables.same_bits_table([row, other], [row, near, {**row, "seed": "3"}])
    lines = text.splitlines()
    assert lines[2].endswith("| yes |") and lines[3].endswith("| no |")
    assert len(lines) == 6  # seed 3 is in the earlier rows only: not compared
    assert lines[-1] == "1 of 2 runs have the same final mean and max, to the bit."


def test_in_short_states_a_direction_only_where_the_interval_excludes_zero():
    def welch(lo: float, hi: float) -> dict[str, object]:
        return {"section": "fitness", "test": "welch", "a": "lamarck,no-novelty",
                "b": "darwin,no-novelty", "difference": (lo + hi) / 2, "difference_low": lo,
                "difference_high": hi, "p": 0.01}  # fmt: skip

    above = tables.in_short({"tests": [welch(0.01, 0.05)]}, None)
    assert "lamarck,no-novelty above darwin,no-novelty" in above
    assert "The paper: a > b, p = 0.039" in above
    spans = tables.in_short({"tests": [welch(-0.01, 0.05)]}, None)
    assert "no difference shown" in spans and "above" not in spans
    sign = [{"condition": "darwin,novelty", "generation": g, "learned": "4", "negative": n}
            for g, n in (("0", "4"), ("1", "3"), ("2", "1"))]  # fmt: skip
    assert "50% of its 8 learned offspring" in tables.in_short({"tests": []}, sign)


def test_the_darwinian_note_follows_the_campaigns_rules(tmp_path):
    import csv
    import json

    from lamarckctl.config import load_config

    text = tables.darwinian_note(None)
    assert "σ₀ = 0.5" in text and "first candidate" not in text and "inherits C" not in text
    # A campaign's note comes from its first seed export's stored config.
    assert tables.seed_config(tmp_path) is None
    export = tmp_path / "seeds" / "seed-1" / "replication-code"
    export.mkdir(parents=True)
    with (export / "experiment.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["id", "name", "config"])
        w.writeheader()
        config = load_config(None, "replication-code").to_dict()
        w.writerow({"id": 1, "name": "replication-code", "config": json.dumps(config)})
    code = tables.darwinian_note(tables.seed_config(tmp_path))
    assert "σ₀ = 0.4699" in code
    assert "U(−1, 1) in generation 0" in code and "C = I" in code.split(";")[-1]
    table = tables.inherited_table({}, config=tables.seed_config(tmp_path))
    assert code in table


def test_the_darwinian_note_says_a_uniform_start_mean_is_not_zero():
    from lamarckctl.config import config_from_mapping

    cfg = config_from_mapping({"learning": {"start_mean": "random"}}, "test")
    note = tables.darwinian_note(cfg)
    assert "U(−1, 1) mean" in note and "mean 0" not in note
