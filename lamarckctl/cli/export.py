"""``lamarckctl export``: an experiment's main tables as CSV or Parquet files."""

from __future__ import annotations

from pathlib import Path

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.data import experiment_of
from lamarckctl.cli.options import EXPERIMENT, FORCE


def export(
    ctx: typer.Context,
    fmt: str = typer.Option("csv", "--format", "-f", help="csv, or parquet (needs pyarrow)."),
    output: Path = typer.Option(Path("export"), "--output", "-o", help="Directory to write into."),
    tables: str | None = typer.Option(
        None,
        "--tables",
        help="Comma-separated tables (default: experiment, run, individual, parent_link, "
        "population, generation_stats; also archive, learning_curve).",
    ),
    experiment: str | None = EXPERIMENT,
    force: bool = FORCE,
) -> None:
    """Write an experiment's main tables as CSV or Parquet files, one per table."""
    from lamarckctl.analysis.data import DEFAULT_TABLES, TABLE_SQL, read_tables
    from lamarckctl.analysis.export import FORMATS, write_tables
    from lamarckctl.cli.console import err, out
    from lamarckctl.cli.options import db_path
    from lamarckctl.errors import ConfigError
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
    with Store.open(db_path(ctx), readonly=True) as store:
        exp, data = read_tables(store, str(experiment_of(store, experiment).id), names)
    checks.output_dir(output, "--output", [f"{t.name}.{fmt}" for t in data], force)
    for path, table in zip(write_tables(data, output, fmt), data, strict=True):
        err.print(f"{table.name}: {len(table.rows)} rows", markup=False)
        out.print(str(path), markup=False)
    err.print(f"exported experiment {exp.name!r} (id {exp.id})", markup=False)
