"""``lamarckctl db``: upgrade a store's schema, show its revision, check it.

Each command takes the store as an optional PATH argument; without it, the global ``--db``
option (or ``LAMARCKCTL_DB``) names it. Only ``upgrade`` writes, and ``--dry-run`` shows what it
would do. A store from a newer lamarckctl, or a file that is not a store, is never changed.
"""

from __future__ import annotations

from pathlib import Path

import typer

from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.main import db_path

app = LamarckTyper(
    help="Upgrade, show and check the store's schema revision.", no_args_is_help=True
)

_PATH_HELP = "The store (default: the global --db)."
_JSON_HELP = "Print plain JSON instead of text."


def _store(ctx: typer.Context, path: Path | None) -> Path:
    return path if path is not None else db_path(ctx)


@app.command("upgrade")
def upgrade(
    ctx: typer.Context,
    path: Path | None = typer.Argument(None, help=_PATH_HELP, show_default=False),
    dry_run: bool = typer.Option(False, "--dry-run", help="Show the revisions, change nothing."),
    as_json: bool = typer.Option(False, "--json", help=_JSON_HELP),
) -> None:
    """Bring a store to this lamarckctl's schema revision (a missing file becomes a new store)."""
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.store import upgrade_store

    result = upgrade_store(_store(ctx, path), dry_run=dry_run)
    if as_json:
        print_json(
            {
                "store": result.store,
                "before": result.before,
                "after": result.after,
                "applied": list(result.applied),
                "dry_run": result.dry_run,
            }
        )
        return
    before = result.before or "empty"
    if not result.applied:
        out.print(f"{result.store}: already at revision {result.after}", markup=False)
    elif result.dry_run:
        out.print(
            f"{result.store}: would upgrade {before} -> {result.after} "
            f"(revisions {', '.join(result.applied)}); nothing changed",
            markup=False,
        )
    else:
        out.print(
            f"{result.store}: upgraded {before} -> {result.after} "
            f"(revisions {', '.join(result.applied)})",
            markup=False,
        )


@app.command("current")
def current(
    ctx: typer.Context,
    path: Path | None = typer.Argument(None, help=_PATH_HELP, show_default=False),
    as_json: bool = typer.Option(False, "--json", help=_JSON_HELP),
) -> None:
    """Show the store's schema revision and this lamarckctl's (read-only)."""
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.store import current_revision

    info = current_revision(_store(ctx, path))
    if as_json:
        print_json(
            {"store": info.store, "revision": info.revision, "head": info.head, "state": info.state}
        )
        return
    note = {
        "current": "(head)",
        "older": f"(older than head {info.head}: run `lamarckctl db upgrade {info.store}`)",
        "newer": f"(newer than this lamarckctl's head {info.head})",
        "empty": "(empty database, no schema yet)",
    }[info.state]
    out.print(f"{info.store}: revision {info.revision or 'none'} {note}", markup=False)


@app.command("check")
def check(
    ctx: typer.Context,
    path: Path | None = typer.Argument(None, help=_PATH_HELP, show_default=False),
    integrity: bool = typer.Option(
        False, "--integrity", help="Also read every page (PRAGMA quick_check; slow on big stores)."
    ),
    as_json: bool = typer.Option(False, "--json", help=_JSON_HELP),
) -> None:
    """Check the store is at head and its schema is what this lamarckctl expects; exit 1 if not."""
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.store import check_store

    store = _store(ctx, path)
    problems = check_store(store, integrity=integrity)
    if as_json:
        print_json({"store": str(store), "ok": not problems, "problems": problems})
    elif problems:
        for p in problems:
            out.print(f"{store}: {p}", markup=False)
    else:
        out.print(f"{store}: ok", markup=False)
    if problems:
        raise typer.Exit(1)
