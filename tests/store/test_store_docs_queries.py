"""Every SQL block of docs/queries.md runs on a store built by the test, and answers."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from store_family import build_family

from lamarckctl.store import Store

DOC = Path(__file__).resolve().parents[2] / "docs" / "queries.md"
BLOCKS = re.findall(r"```sql\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.DOTALL)


@pytest.fixture(scope="module")
def family_store() -> tuple[Store, dict[str, int]]:
    st = Store.open(":memory:")
    fam = build_family(st)
    run = fam.run_ids[0]
    st.tag_run(run, add=["pilot"])  # recipe 17 selects by tag
    st.set_run_note(run, "the lamarck run")
    yield st, {"run": run, "individual": fam.ids[run]["H"]}
    st.close()


def test_the_page_has_at_least_eight_queries() -> None:
    assert len(BLOCKS) >= 8


@pytest.mark.parametrize("sql", BLOCKS, ids=[f"query{i + 1}" for i in range(len(BLOCKS))])
def test_every_documented_query_runs_and_returns_rows(
    family_store: tuple[Store, dict[str, int]], sql: str
) -> None:
    st, params = family_store
    res = st.query(sql, params)
    assert res.columns and res.rows, sql


def test_documented_answers_on_the_family(family_store: tuple[Store, dict[str, int]]) -> None:
    st, params = family_store
    sections = re.split(r"^## (\d+)\.", DOC.read_text(encoding="utf-8"), flags=re.M)[1:]
    by_heading = {
        number: re.findall(r"```sql\n(.*?)```", body, flags=re.DOTALL)[0]
        for number, body in zip(sections[::2], sections[1::2], strict=True)
    }
    # 3: the donor chain of H is H -> F -> A.
    chain = st.query(by_heading["3"], params)
    ids = [row[1] for row in chain.rows]
    assert [st.get_individual(i).generation for i in ids] == [2, 1, 0]
    assert st.donor(ids[0]) == ids[1] and st.donor(ids[1]) == ids[2]
    # 5: of the 3 crossover children per run, F and J had parent A as donor, H parent B.
    share = st.query(by_heading["5"], params).rows
    assert {(r[0], r[2], r[3]) for r in share} == {("darwin", 2, 1), ("lamarck", 2, 1)}
    # 17: the tagged run, with its note and its experiment's planned generations (none given
    # in the family's config: NULL).
    tagged = st.query(by_heading["17"], params).rows
    assert [(r[1], r[2], r[8]) for r in tagged] == [(params["run"], "lamarck", "the lamarck run")]
    # 11: A and I, and B and J, share a body.
    clones = st.query(by_heading["11"], params).rows
    assert [r[1] for r in clones] == [2, 2]
