"""Every generated part of the studies' write-ups equals what its tables code makes from the
committed files: a number in docs/ that no longer follows from its files fails here."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from studies.blocks import read_block

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _replication() -> str:
    from studies.replication import tables

    return tables.render(DOCS / "replication")


def _against() -> str:
    from studies.replication import tables

    r = DOCS / "replication"
    return tables.render_against(r, r / "unpinned", r / "first-form-runs.csv")


def _replication_code() -> str:
    from studies.replication import tables

    return tables.render(DOCS / "replication-code")


def _inheritance() -> str:
    from studies.inheritance import tables

    return tables.render(DOCS / "inheritance")


def _transfer() -> str:
    from studies.transfer import tables

    return tables.render(DOCS / "transfer")


def _transfer_pilot() -> str:
    from studies.transfer import tables
    from studies.transfer.design import Design

    return tables.render_pilot(DOCS / "transfer" / "pilot", Design())


def _regimes() -> str:
    from studies.replication import regimes
    from studies.transfer.tables import first_lifetime

    text, code = DOCS / "replication", DOCS / "replication-code"
    return regimes.render(regimes.load(text, code), first_lifetime(DOCS / "transfer"))


CASES: list[tuple[str, str, Callable[[], str]]] = [
    ("replication.md", "tables", _replication),
    ("replication.md", "against", _against),
    ("inheritance.md", "tables", _inheritance),
    ("transfer.md", "tables", _transfer),
    ("transfer.md", "pilot", _transfer_pilot),
    ("replication-code.md", "regimes", _regimes),
    ("replication-code.md", "tables", _replication_code),
]


@pytest.mark.parametrize(("doc", "block", "make"), CASES, ids=[f"{d}:{b}" for d, b, _ in CASES])
def test_the_generated_block_follows_from_the_committed_files(doc, block, make):
    committed = read_block(DOCS / doc, block)
    assert committed is not None, f"docs/{doc} has no {block} block"
    assert make() == committed, (
        f"docs/{doc}'s {block} block differs from its files: regenerate it (the command is "
        "in the doc)"
    )


def test_every_generated_block_of_the_docs_is_checked_here():
    import re

    found = {
        (path.name, m.group(1))
        for path in DOCS.glob("*.md")
        for m in re.finditer(r"<!-- ([a-z-]+):begin -->", path.read_text())
    }
    assert found == {(doc, block) for doc, block, _ in CASES}
