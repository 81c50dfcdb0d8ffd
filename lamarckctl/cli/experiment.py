"""``lamarckctl experiment``: compare experiments' configs, tag them, keep notes, remove one.

An experiment is named by its name or id, as ``--experiment`` names it (``inspect
experiments`` lists them). ``diff`` only reads; ``tag``, ``note`` and ``rm`` write.
"""

from __future__ import annotations

import json
from typing import Any

import typer

from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.options import JSON

__all__ = ["app"]

app = LamarckTyper(
    help="Compare experiments' configs, tag them, keep a note with them, remove one.",
    no_args_is_help=True,
)

_NAME_HELP = "Experiment name or id (`inspect experiments` lists them)."
NAME = typer.Argument(..., metavar="EXPERIMENT", help=_NAME_HELP)


def _plain(value: Any) -> Any:
    from lamarckctl.config import ABSENT

    return None if value is ABSENT else value


def _shown(value: Any) -> str:
    from lamarckctl.config import ABSENT

    return "(absent)" if value is ABSENT else json.dumps(value)


@app.command("diff")
def diff(
    ctx: typer.Context,
    a: str = typer.Argument(..., metavar="A", help=_NAME_HELP),
    b: str = typer.Argument(..., metavar="B", help="The experiment to compare with."),
    as_json: bool = JSON,
) -> None:
    """The config keys in which two experiments differ, with both values.

    workers.* never changes results (SPEC §11); every other key can.
    """
    from lamarckctl.cli.console import err, out, print_json, print_table, table
    from lamarckctl.cli.data import read_config
    from lamarckctl.cli.inspect import open_readonly
    from lamarckctl.config import config_differences

    with open_readonly(ctx) as store:
        exp_a, exp_b = store.find_experiment(a), store.find_experiment(b)
    for exp in (exp_a, exp_b):
        read_config(ctx, exp)  # names a config today's rules refuse, once
    rows = config_differences(exp_a.config, exp_b.config)
    if as_json:
        print_json(
            {
                "a": exp_a.name,
                "b": exp_b.name,
                "differences": [{"key": k, "a": _plain(va), "b": _plain(vb)} for k, va, vb in rows],
            }
        )
        return
    if not rows:
        same = f"experiments {exp_a.name!r} and {exp_b.name!r} have the same config"
        out.print(same, markup=False)
        return
    t = table(["key", exp_a.name, exp_b.name])
    for key, va, vb in rows:
        t.add_row(key, _shown(va), _shown(vb))
    print_table(t)
    if all(k.startswith("workers.") for k, _, _ in rows):
        err.print("note: they differ in workers.* only, which never changes results", markup=False)


def _writable(ctx: typer.Context):  # type: ignore[no-untyped-def]
    from lamarckctl.cli.options import db_path
    from lamarckctl.driver.setup import open_store

    store, _ = open_store(db_path(ctx))
    return store


@app.command("tag")
def tag(
    ctx: typer.Context,
    name: str = NAME,
    tags: list[str] = typer.Argument(..., metavar="TAG", help="Tags to add (or remove)."),
    remove: bool = typer.Option(False, "--remove", help="Remove these tags instead."),
) -> None:
    """Tag an experiment (tags have no spaces or commas; `inspect experiments` shows them)."""
    from lamarckctl.cli.console import out

    with _writable(ctx) as store:
        exp = store.find_experiment(name)
        if remove:
            now = store.tag_experiment(exp.id, remove=tags)
        else:
            now = store.tag_experiment(exp.id, add=tags)
    out.print(f"experiment {exp.name!r}: tags {', '.join(now) or 'none'}", markup=False)


@app.command("note")
def note(
    ctx: typer.Context,
    name: str = NAME,
    text: str | None = typer.Argument(None, metavar="TEXT", help="The note (replaces the old)."),
    clear: bool = typer.Option(False, "--clear", help="Remove the note."),
) -> None:
    """Keep a note with an experiment (shown by `inspect experiments`)."""
    from lamarckctl.cli.console import out
    from lamarckctl.cli.runs import _note_value

    value = _note_value(text, clear)
    with _writable(ctx) as store:
        exp = store.find_experiment(name)
        store.set_experiment_note(exp.id, value)
    said = "note cleared" if value is None else "note kept"
    out.print(f"experiment {exp.name!r}: {said}", markup=False)


@app.command("rm")
def rm(
    ctx: typer.Context,
    name: str = NAME,
    dry_run: bool = typer.Option(
        False, "--dry-run", help="Show what would be removed; change nothing."
    ),
    yes: bool = typer.Option(False, "--yes", "-y", help="Remove without asking."),
    as_json: bool = JSON,
) -> None:
    """Remove an experiment with all its runs and everything they own, in one transaction.

    Refused while one of its runs is held by a live driver; stop the driver first.
    """
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.cli.runs import confirm, held_gone, in_order, removal_lines
    from lamarckctl.driver.liveness import STALE_AFTER_S

    with _writable(ctx) as store:
        exp = store.find_experiment(name)
        counts = store.owned_rows(experiment_id=exp.id)
        what = f"experiment {exp.name!r} (id {exp.id})"
        if dry_run:
            if as_json:
                print_json({"experiment": exp.name, "would_remove": counts, "dry_run": True})
            else:
                out.print(f"would remove {what}: {removal_lines(counts)}", markup=False)
            return
        confirm(f"{what} ({removal_lines(counts)})", yes)
        removed = store.remove(
            experiment_id=exp.id,
            stale_after_s=STALE_AFTER_S,
            known_gone=held_gone(store, experiment_id=exp.id),
        )
        store.reclaim_space()
    if as_json:
        print_json({"experiment": exp.name, "removed": removed, "dry_run": False})
        return
    out.print(f"removed {what}: {removal_lines(in_order(removed, counts))}", markup=False)
