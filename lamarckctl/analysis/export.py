"""Writing tables as files for pandas and friends: CSV always, Parquet with pyarrow.

CSV: a header row, then one row per record; an empty field is NULL; floats are written with
``repr`` (round-trip exact); booleans as ``True``/``False``. Parquet: one file per table, column
types inferred from the values by pyarrow (the optional extra ``parquet``).
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

from lamarckctl.analysis.data import Table
from lamarckctl.errors import ConfigError

__all__ = ["FORMATS", "write_csv", "write_parquet", "write_tables"]

FORMATS: tuple[str, ...] = ("csv", "parquet")


def write_csv(table: Table, path: Path) -> Path:
    """Write ``table`` to ``path`` as CSV (UTF-8, header row, NULL as an empty field)."""
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(table.columns)
        for row in table.rows:
            writer.writerow(["" if v is None else repr(v) if isinstance(v, float) else v
                             for v in row])  # fmt: skip
    return path


def write_parquet(table: Table, path: Path) -> Path:
    """Write ``table`` to ``path`` as Parquet.

    Raises:
        ConfigError: pyarrow is not installed.
    """
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ConfigError(
            "Parquet needs pyarrow: pip install 'lamarckctl[parquet]', or use --format csv"
        ) from None
    columns = {c: [r[i] for r in table.rows] for i, c in enumerate(table.columns)}
    pq.write_table(pa.table(columns), path)
    return path


def write_tables(tables: Sequence[Table], out_dir: Path, fmt: str) -> list[Path]:
    """Write each table to ``out_dir/NAME.FORMAT``.

    Raises:
        ConfigError: unknown format, a directory that is a file, or a file that cannot be written.
    """
    if fmt not in FORMATS:
        raise ConfigError(f"--format {fmt!r} is unknown; use one of {', '.join(FORMATS)}")
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"--output {out_dir} is a file; give a directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    writer = write_csv if fmt == "csv" else write_parquet
    try:
        return [writer(t, out_dir / f"{t.name}.{fmt}") for t in tables]
    except OSError as exc:
        raise ConfigError(f"cannot write into {out_dir}: {exc.strerror or exc}") from None
