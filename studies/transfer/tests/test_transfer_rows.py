"""The transfer study's committed rows reproduce: recomputing one child gives its row.

docs/transfer/donors/*.csv (the campaign) and docs/transfer/pilot/donors/*.csv (the pilot) hold
one row per child. A row is a function of the campaign's design.json, the donor and child
indices and the floating-point arithmetic, so it can only be checked where the fingerprint key
recorded beside the rows (machine.json, `lamarckctl fingerprint --json`) matches this
machine's; elsewhere the test is skipped and says why. Recomputing a child learns its donor
(400 episodes at the replication budget, 1000 more for a long donor) and the child three
times: about two core-minutes, so it is slow-marked (`make test-slow`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from studies.transfer.campaign import child_row, learn_donor, read_rows
from studies.transfer.design import Design, choose_children

ROOT = Path(__file__).resolve().parents[3]
DOCS = ROOT / "docs" / "transfer"


def _skip_unless_same_arithmetic(folder: Path) -> str:
    from lamarckctl.arithmetic import current

    recorded = folder / "machine.json"
    if not recorded.exists():
        pytest.skip(
            f"{folder.relative_to(ROOT)}/machine.json is missing: the arithmetic is unknown"
        )
    theirs = json.loads(recorded.read_text())["key"]
    mine = current().key
    if mine != theirs:
        pytest.skip(
            f"this machine's arithmetic ({mine}) differs from the one that made "
            f"{folder.relative_to(ROOT)} ({theirs}); `lamarckctl fingerprint` says how"
        )
    return mine


@pytest.mark.slow
@pytest.mark.timeout(3600)
@pytest.mark.parametrize("folder", [DOCS, DOCS / "pilot"], ids=["campaign", "pilot"])
def test_a_committed_row_is_reproduced_by_recomputing_its_child(folder):
    if not (folder / "donors").exists():
        pytest.skip(f"{folder.relative_to(ROOT)} has no committed rows")
    key = _skip_unless_same_arithmetic(folder)
    design = Design.from_json(json.loads((folder / "design.json").read_text()))
    rows = read_rows(folder)
    # The first child of the first donor without the long lifetime (the cheaper one).
    row = next((r for r in rows if r["long"] == "0"), rows[0])
    d, j = int(row["donor"]), int(row["child"])
    donor = learn_donor(design, d)
    child = choose_children(design, d, donor.body)[j]
    again = child_row(design, donor, child, key)
    assert again["body"] == row["body"]
    for column, value in row.items():
        if column in ("operator", "body", "fingerprint") or value == "":
            assert again[column] == value, column
            continue
        x, y = float(again[column]), float(value)
        assert (math.isnan(x) and math.isnan(y)) or x == pytest.approx(y, abs=1e-9), column
