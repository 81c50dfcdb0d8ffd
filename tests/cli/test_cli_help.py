"""Every command's ``--help`` at 80 columns: conventional metavars, whole sentences, defaults."""

from __future__ import annotations

import re

import pytest
import typer
from typer.core import TyperOption

from lamarckctl.cli.command import metavar
from lamarckctl.cli.docgen import iter_commands
from lamarckctl.cli.main import app

ROOT = typer.main.get_command(app)
COMMANDS = [(path, cmd) for path, cmd in iter_commands(ROOT)]
#: What Typer writes where a conventional CLI has a metavar: <str>, <int range>, list[str], [x>=0].
TYPE_NAMES = re.compile(r"<\w[^>]*>|\blist\[|\b(int|str|float|bool) range\b|\[x[<>]=|\{\w+\}")
CONVENTIONAL = {"INTEGER", "FLOAT", "TEXT", "PATH"}


def _help(runner, path: tuple[str, ...]) -> str:
    res = runner.invoke(app, [*path, "--help"], env={"COLUMNS": "80"}, terminal_width=80)
    assert res.exit_code == 0, res.output
    return res.stdout


@pytest.mark.parametrize("path", [p for p, _ in COMMANDS], ids=lambda p: " ".join(p) or "root")
def test_help_reads_cleanly_at_80_columns(runner, path):
    text = _help(runner, path)
    assert text.startswith(f"Usage: lamarckctl {' '.join(path)}".rstrip())
    assert all(len(line) <= 80 for line in text.splitlines()), text
    assert not TYPE_NAMES.search(text), TYPE_NAMES.search(text)
    assert "╭" not in text and "│" not in text  # no boxes
    # No description cut short: the commands list shows whole first sentences.
    assert not [ln for ln in text.splitlines()[1:] if ln.rstrip().endswith("...")], text


@pytest.mark.parametrize("path", [p for p, _ in COMMANDS], ids=lambda p: " ".join(p) or "root")
def test_metavars_are_conventional_and_flags_have_none(path):
    cmd = dict(COMMANDS)[path]
    for p in cmd.params:
        m = metavar(p)
        if isinstance(p, TyperOption) and p.is_flag:
            assert m is None, p.name
        elif isinstance(p, TyperOption):
            assert m is not None and m == m.upper() and " " not in m, (p.name, m)
        else:  # an argument: its name, in capitals
            assert m is not None and m.isupper(), (p.name, m)


@pytest.mark.parametrize("path", [p for p, _ in COMMANDS], ids=lambda p: " ".join(p) or "root")
def test_defaults_are_shown(path):
    cmd = dict(COMMANDS)[path]
    ctx = typer.Context(cmd, info_name="lamarckctl")
    for p in cmd.params:
        if not isinstance(p, TyperOption) or p.is_flag or p.default in (None, [], ()):
            continue
        _, text = p.get_help_record(ctx)
        assert re.search(r"\[(.*; )?default: ", text), (p.name, text)


def test_usage_names_arguments_conventionally(runner):
    assert "Usage: lamarckctl body distance [OPTIONS] A B" in _help(runner, ("body", "distance"))
    assert "Usage: lamarckctl db check [OPTIONS] [PATH]" in _help(runner, ("db", "check"))
    assert "Usage: lamarckctl inspect run [OPTIONS] RUN" in _help(runner, ("inspect", "run"))


def test_options_show_conventional_metavars_and_dynamic_defaults(runner):
    text = " ".join(_help(runner, ("run",)).split())
    assert "--seed INTEGER" in text and "-j, --workers INTEGER" in text
    assert "--config PATH" in text and "--inheritance TEXT" in text
    assert "--dry-run Show what would run" in text  # a flag: no metavar
    assert "default: paper for a new store" in text
    assert "Without a store, one is created" in text  # the description, re-wrapped whole
    used = set(re.findall(r"--[\w-]+ ([A-Z]+)\b", text))
    assert used <= CONVENTIONAL | {"SEEDS"}, used


def test_the_docs_reference_has_every_argument_with_its_help():
    from lamarckctl.cli.docgen import render

    doc = render()
    assert "| `ID` | The individual id. |" in doc
    assert "| `FILE` | A body JSON file, or - for stdin. |" in doc
    assert "| `--seed INTEGER` |" in doc and "| `--dry-run` |" in doc
    assert "## Exit codes and errors" in doc


def test_the_cli_bounds_agree_with_the_packages():
    from lamarckctl.body import MAX_RANDOM_DEPTH
    from lamarckctl.bounds import MAX_INTEGER
    from lamarckctl.cli import body as body_cli
    from lamarckctl.store.records import MAX_INTEGER as STORE_MAX

    assert body_cli._MAX_DEPTH == MAX_RANDOM_DEPTH
    assert MAX_INTEGER == STORE_MAX == 2**63 - 1
