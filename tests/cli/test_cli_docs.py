"""The CLI reference in docs/ is current and every command has help (no docs drift)."""

from pathlib import Path

import typer

from lamarckctl.cli.docgen import iter_commands, render
from lamarckctl.cli.main import app

ROOT = Path(__file__).resolve().parents[2]


def test_every_command_has_help_text():
    root = typer.main.get_command(app)
    missing = [" ".join(p) for p, c in iter_commands(root) if p and not (c.help or "").strip()]
    assert missing == []


def test_docs_cli_md_is_current():
    text = (ROOT / "docs" / "cli.md").read_text()
    assert text == render(), "docs/cli.md is stale: run `make docs`"


def test_every_command_group_is_mentioned_in_the_docs_index():
    root = typer.main.get_command(app)
    index = (ROOT / "docs" / "index.md").read_text()
    top = {p[0] for p, _ in iter_commands(root) if len(p) == 1}
    assert {name for name in top if f"`{name}`" not in index} == set()
