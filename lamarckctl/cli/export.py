"""``lamarckctl export``: an experiment's main tables as CSV or Parquet files.

Each experiment's files go into a folder of its own under ``--output`` (named after it), so
exports of several experiments into one directory never collide.
"""

from __future__ import annotations

from pathlib import Path

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.data import experiment_of
from lamarckctl.cli.options import EXPERIMENT, FORCE


def export(
    ctx: typer.Context,
    fmt: str = typer.Option(
        "csv", "--format", "-f", help="csv, or parquet (needs pyarrow: the analysis extra)."
    ),
    output: Path = typer.Option(
        Path("export"),
        "--output",
        "-o",
        help="Directory to write into; each experiment's files go into OUTPUT/EXPERIMENT/.",
    ),
    tables: str | None = typer.Option(
        None,
        "--tables",
        help="Comma-separated tables (default: experiment, run, individual, parent_link, "
        "population, generation_stats, archive, fingerprint, worker, experiment_tag, run_tag; also "
        "learning_curve).",
    ),
    experiment: str | None = EXPERIMENT,
    every: bool = typer.Option(False, "--all", help="Export every experiment of the store."),
    force: bool = FORCE,
) -> None:
    """Write an experiment's main tables as CSV or Parquet files, one per table.

    The files go into OUTPUT/EXPERIMENT/ (the experiment's name; made safe for a file name,
    with its id, where it must be). individual, population and generation_stats carry their
    run's condition as columns: experiment, condition, inheritance, objective, seed. Times
    (the ..._at columns) are UTC: ISO 8601 text in CSV, timestamps in Parquet. manifest.json,
    written last, records each file's rows and SHA-256; db import checks it.
    """
    from lamarckctl.analysis.data import DEFAULT_TABLES, TABLE_SQL, read_tables
    from lamarckctl.analysis.export import (
        FORMATS,
        MANIFEST,
        experiment_folder,
        write_manifest,
        write_tables,
    )
    from lamarckctl.cli.console import err, out
    from lamarckctl.cli.options import db_path
    from lamarckctl.errors import ConfigError, NotFoundError
    from lamarckctl.store.api import Store

    fmt = fmt.lower()
    if fmt not in FORMATS:
        raise ConfigError(f"--format {fmt!r} is unknown; use one of {', '.join(FORMATS)}")
    names = DEFAULT_TABLES if tables is None else tuple(t.strip() for t in tables.split(","))
    if "" in names:
        raise ConfigError("--tables: an empty table name; separate names with single commas")
    unknown = [t for t in names if t not in TABLE_SQL]
    if unknown:
        raise ConfigError(
            f"--tables: {unknown[0]!r} is not a table; use some of {', '.join(TABLE_SQL)}"
        )
    if every and experiment is not None:
        raise ConfigError("use either --experiment or --all, not both")
    if output.exists() and not output.is_dir():
        raise ConfigError(f"--output {output}: is a file; give a directory")
    with Store.open(db_path(ctx), readonly=True) as store:
        if every:
            keys = [str(e.id) for e in store.list_experiments()]
            if not keys:
                raise NotFoundError(f"{store.label} has no experiment to export")
        else:
            keys = [str(experiment_of(store, experiment).id)]
        exports = [read_tables(store, key, names) for key in keys]
    folders = [output / experiment_folder(exp.name, exp.id) for exp, _ in exports]
    for folder, (_, data) in zip(folders, exports, strict=True):  # all checked before writing
        files = [f"{t.name}.{fmt}" for t in data] + [MANIFEST]
        checks.output_dir(folder, "--output", files, force)
    for folder, (exp, data) in zip(folders, exports, strict=True):
        (folder / MANIFEST).unlink(missing_ok=True)  # never one that describes other files
        paths = write_tables(data, folder, fmt)
        for path in [*paths, write_manifest(data, paths, folder)]:
            out.print(str(path), markup=False)
        rows = ", ".join(f"{t.name} {len(t.rows)}" for t in data)
        err.print(
            f"exported experiment {exp.name!r} (id {exp.id}) into {folder}: rows {rows}",
            markup=False,
        )
