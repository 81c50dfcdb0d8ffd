"""The regime's table in the docs is the one the code defines (a drift test)."""

from __future__ import annotations

from pathlib import Path

import pytest

from lamarckctl.regime import rules_markdown

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.mark.parametrize("page", ["config.md", "reproducing.md"])
def test_the_docs_show_the_regimes_table(page):
    text = (DOCS / page).read_text(encoding="utf-8")
    assert rules_markdown() in text, f"docs/{page}: regenerate the table from rules_markdown()"
