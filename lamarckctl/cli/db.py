"""``lamarckctl db``: upgrade a store's schema, show its revision and size, check it, vacuum it,
back it up, import exports into it.

Each command takes the store as an optional PATH argument; without it, the global ``--db``
option (or ``LAMARCKCTL_DB``) names it (``backup`` takes its destination instead, ``import``
the folders to read). Only ``upgrade``, ``vacuum`` and ``import`` write to the store, and
``upgrade --dry-run`` shows what it would do.
A store from a newer lamarckctl, or a file that is not a store, is never changed.
"""

from __future__ import annotations

from pathlib import Path

import typer

from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.options import db_path

app = LamarckTyper(
    help="Upgrade, show and check the store's schema revision; give free space back; back it up; "
    "import exports.",
    no_args_is_help=True,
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
    """Show the store's schema revision and this lamarckctl's, and its size (read-only)."""
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.store import current_revision
    from lamarckctl.store.space import store_space

    info = current_revision(_store(ctx, path))
    space = store_space(_store(ctx, path))
    if as_json:
        print_json(
            {
                "store": info.store,
                "revision": info.revision,
                "head": info.head,
                "state": info.state,
                "file_bytes": None if space is None else space.file_bytes,
                "wal_bytes": None if space is None else space.wal_bytes,
                "free_bytes": None if space is None else space.free_bytes,
                "auto_vacuum": None if space is None else space.auto_vacuum,
            }
        )
        return
    note = {
        "current": "(head)",
        "older": f"(older than head {info.head}: run `lamarckctl db upgrade {info.store}`)",
        "newer": f"(newer than this lamarckctl's head {info.head})",
        "empty": "(empty database, no schema yet)",
    }[info.state]
    out.print(f"{info.store}: revision {info.revision or 'none'} {note}", markup=False)
    if space is not None:
        out.print(f"{info.store}: {_space_line(space)}", markup=False)


def _mb(n: int) -> str:
    return f"{n / 1e6:.1f} MB"


def _space_line(space) -> str:  # type: ignore[no-untyped-def]
    hint = "" if space.auto_vacuum == "incremental" else "; `lamarckctl db vacuum` gives them back"
    return (
        f"file {_mb(space.file_bytes)} + log {_mb(space.wal_bytes)}, of which "
        f"{_mb(space.free_bytes)} free pages (auto-vacuum {space.auto_vacuum}{hint})"
    )


@app.command("vacuum")
def vacuum(
    ctx: typer.Context,
    path: Path | None = typer.Argument(None, help=_PATH_HELP, show_default=False),
    as_json: bool = typer.Option(False, "--json", help=_JSON_HELP),
) -> None:
    """Rewrite the store without free pages and with incremental auto-vacuum from then on.

    Stores created by this lamarckctl give pruned space back as they run; use this once on an
    older store. It rewrites the whole file: it needs about the file's size in free disk space,
    and no other process may use the store meanwhile.
    """
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.store.space import vacuum_store

    result = vacuum_store(_store(ctx, path))
    if as_json:
        print_json(
            {
                "store": result.store,
                "before_bytes": result.before.total_bytes,
                "after_bytes": result.after.total_bytes,
                "auto_vacuum": result.after.auto_vacuum,
            }
        )
        return
    out.print(
        f"{result.store}: {_mb(result.before.total_bytes)} -> {_mb(result.after.total_bytes)} "
        f"(auto-vacuum {result.after.auto_vacuum})",
        markup=False,
    )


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


@app.command("backup")
def backup(
    ctx: typer.Context,
    destination: Path = typer.Argument(..., metavar="DEST", help="The file to write the copy to."),
    force: bool = typer.Option(False, "--force", help="Write over DEST if it exists."),
    as_json: bool = typer.Option(False, "--json", help=_JSON_HELP),
) -> None:
    """Copy the store (the global --db) to DEST, safely while runs are writing to it.

    Uses SQLite's online backup: the copy is the store as of one moment, every transaction
    whole, and drivers writing meanwhile are not held up. Do this rather than copying the file
    (a copy taken mid-write, or without its -wal file, can be torn or miss the latest commits).
    """
    from lamarckctl.cli import checks
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.errors import NotFoundError
    from lamarckctl.store.backup import backup_store

    source = db_path(ctx)
    if not source.is_file():
        raise NotFoundError(f"no store at {source}; give the store to copy with --db PATH")
    checks.output_file(destination, "DEST", force)
    result = backup_store(source, destination, overwrite=force)
    if as_json:
        print_json(
            {
                "store": result.source,
                "backup": result.destination,
                "revision": result.revision,
                "bytes": result.bytes,
            }
        )
        return
    out.print(
        f"{result.source}: backed up to {result.destination} ({_mb(result.bytes)}, revision "
        f"{result.revision})",
        markup=False,
    )


@app.command("import")
def import_(
    ctx: typer.Context,
    folders: list[Path] = typer.Argument(
        ...,
        metavar="FOLDER...",
        help="Folders `lamarckctl export` wrote (CSV): OUTPUT/EXPERIMENT/, one experiment each.",
    ),
    finished_only: bool = typer.Option(
        False, "--finished-only", help="Leave out runs that are not done instead of refusing."
    ),
    as_json: bool = typer.Option(False, "--json", help=_JSON_HELP),
) -> None:
    """Read exports back into the store (the global --db; made if missing), as one experiment.

    For a campaign split across machines or sessions: export each part's experiment, then
    import the folders into one store, and `stats`, `plot`, `report`, `query` see one
    experiment. An experiment is matched by name and must have the same config; runs are
    finished runs, each condition and seed once; rows get new ids, values are kept exactly.
    Imported runs have no CMA states or controllers: they can be analysed, not extended or
    rendered. All folders are imported in one transaction, or nothing is.
    """
    from lamarckctl.cli.console import err, out, print_json
    from lamarckctl.store.api import Store
    from lamarckctl.store.imports import read_export

    exports = [read_export(f) for f in folders]  # a folder that is not an export makes no store
    path = db_path(ctx)
    new_store = not path.exists()
    try:
        with Store.open(path, create=True) as store:
            results = store.import_exports(exports, finished_only=finished_only)
            label = store.label
    except Exception:
        if new_store:  # a refused import into a new store leaves no empty store behind
            for leftover in (
                path,
                path.with_name(path.name + "-wal"),
                path.with_name(path.name + "-shm"),
            ):
                leftover.unlink(missing_ok=True)
        raise
    if as_json:
        print_json(
            [
                {
                    "folder": r.folder,
                    "experiment": r.experiment,
                    "experiment_id": r.experiment_id,
                    "created": r.created,
                    "runs": list(r.runs),
                    "left_out": list(r.left_out),
                    "rows": r.rows,
                }
                for r in results
            ]
        )
        return
    for r in results:
        made = "a new experiment" if r.created else "its existing experiment"
        rows = ", ".join(f"{t} {n}" for t, n in r.rows.items())
        out.print(
            f"{r.folder}: {len(r.runs)} runs into {made} {r.experiment!r} (id {r.experiment_id}) "
            f"of {label}: rows {rows}",
            markup=False,
        )
        if r.left_out:
            err.print(
                f"{r.folder}: left out {len(r.left_out)} unfinished runs (export ids "
                f"{', '.join(map(str, r.left_out))})",
                markup=False,
            )
