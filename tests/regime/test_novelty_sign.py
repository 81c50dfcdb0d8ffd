"""Novelty's sign, measured: studies/replication/novelty_sign.py and the tables that show it."""

from __future__ import annotations

import csv
import importlib
from pathlib import Path

import pytest

from lamarckctl.store.api import Store

ROOT = Path(__file__).resolve().parents[2]


#: The studies' modules these tests read, by their former script names.
MODULES = {
    "novelty_sign": "studies.replication.novelty_sign",
    "replication_tables": "studies.replication.tables",
    "inheritance_tables": "studies.inheritance.tables",
}


def _script(name: str):
    return importlib.import_module(MODULES[name])


def test_the_negative_share_counts_the_learned_individuals_born_each_generation(code_store):
    script = _script("novelty_sign")
    rows = script.rows(code_store, "code")
    with Store.open(code_store, readonly=True) as st:
        for run in st.list_runs():
            cond = f"{run.inheritance.value},novelty"
            for g in range(4):
                born = [r for r in st.individuals(run.id, generation=g) if r.status.value == "ok"]
                row = next(r for r in rows if r["condition"] == cond and r["generation"] == g)
                assert row["learned"] == len(born)
                assert row["negative"] == sum(1 for r in born if r.fitness < 0)
    # The novelty it ranks by is the one the run scored each individual with at its birth.
    from coderuns import code_config

    with Store.open(code_store, readonly=True) as st:
        run = st.list_runs()[0]
        birth = script.birth_novelty(st, run, code_config())
        for g in range(4):
            for e in st.population(run.id, g):
                if st.get_individual(e.individual_id).generation == g:
                    assert birth[e.individual_id] == e.novelty


def test_the_tables_show_the_sign_from_the_committed_files(tmp_path):
    tables = _script("inheritance_tables")
    offspring = [
        {"condition": "darwin,novelty", "generation": "1", "status": "ok", "fitness": "-0.1"},
        {"condition": "darwin,novelty", "generation": "1", "status": "ok", "fitness": "0.2"},
        {"condition": "darwin,novelty", "generation": "1", "status": "nonviable", "fitness": "0"},
    ]
    text = tables.negative_table(offspring, tmp_path)
    assert "| darwin,novelty | 50% of 2 |" in text
    with (tmp_path / "novelty_sign.csv").open("w", newline="") as fh:
        w = csv.DictWriter(
            fh,
            fieldnames=[
                "condition",
                "generation",
                "learned",
                "negative",
                "negative_share",
                "rho_novelty_combined",
                "rho_novelty_survived",
            ],
        )
        w.writeheader()
        w.writerow(
            {
                "condition": "darwin,novelty",
                "generation": 1,
                "learned": 2,
                "negative": 1,
                "negative_share": 0.5,
                "rho_novelty_combined": -0.9,
                "rho_novelty_survived": "",
            }
        )
    assert "50% of 2 (ρ -0.9 / –)" in tables.negative_table(offspring, tmp_path)


@pytest.mark.parametrize("present", [False, True])
def test_the_replication_tables_say_what_is_not_measured(tmp_path, present):
    rt = _script("replication_tables")
    if present:
        (tmp_path / "novelty_sign.csv").write_text(
            "condition,generation,learned,negative,negative_share,rho_novelty_combined,"
            'rho_novelty_survived\n"darwin,novelty",0,4,3,0.75,,\n'
        )
    text = rt.novelty_sign_table(rt.load_novelty_sign(tmp_path), ["darwin,novelty"])
    assert ("75% of 4" in text) == present
    assert ("Not measured" in text) == (not present)
