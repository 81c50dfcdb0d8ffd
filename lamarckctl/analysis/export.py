"""Writing tables as files for pandas and friends: CSV always, Parquet with pyarrow.

CSV: a header row, then one row per record; an empty field is NULL; floats are written with
``repr`` (round-trip exact); booleans as ``True``/``False``; times (every ``..._at`` column) as
ISO 8601 in UTC with the offset, ``2025-01-06T12:00:00.123456+00:00`` (pandas:
``parse_dates=[...]`` gives ``datetime64[ns, UTC]``). Parquet: one file per table, times typed
``timestamp[us, tz=UTC]``, the other column types inferred from the values by pyarrow (the
optional extra ``analysis``, or ``parquet``).

An experiment's files go into a folder of their own (:func:`experiment_folder`), so the exports
of several experiments into one directory never write over each other. Beside them,
``manifest.json`` (:func:`write_manifest`) records each file's rows and SHA-256 (line ends
aside), written last: ``db import`` checks it, so a file changed or cut after the export — even
at a line end, where CSV alone cannot tell — is refused.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

from lamarckctl.analysis.data import Table, is_timestamp
from lamarckctl.errors import ConfigError
from lamarckctl.store import manifest
from lamarckctl.store.manifest import MANIFEST

__all__ = [
    "FORMATS",
    "MANIFEST",
    "experiment_folder",
    "write_csv",
    "write_manifest",
    "write_parquet",
    "write_tables",
]


_SAFE = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-")


def experiment_folder(name: str, experiment_id: int) -> str:
    """The folder an experiment's export goes into: its name where that is a safe file name
    (letters, digits, ``. _ -``, not starting with a dot), else the name made safe with its id
    (``my_study-3`` for ``my study``). Two experiments never share a folder: names are unique,
    and a name made safe carries its id."""
    if name and name[0] != "." and set(name) <= _SAFE:
        return name
    safe = "".join(ch if ch in _SAFE else "_" for ch in name).lstrip(".") or "experiment"
    return f"{safe}-{experiment_id}"


def _csv_value(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, datetime):
        return v.isoformat()
    return v


FORMATS: tuple[str, ...] = ("csv", "parquet")


def write_csv(table: Table, path: Path) -> Path:
    """Write ``table`` to ``path`` as CSV (UTF-8, header row, NULL as an empty field)."""
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(table.columns)
        for row in table.rows:
            writer.writerow([_csv_value(v) for v in row])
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
            "Parquet needs pyarrow: pip install 'lamarckctl[analysis]', or use --format csv"
        ) from None
    when = pa.timestamp("us", tz="UTC")
    columns = {
        c: pa.array([r[i] for r in table.rows], type=when if is_timestamp(c) else None)
        for i, c in enumerate(table.columns)
    }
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


def write_manifest(tables: Sequence[Table], paths: Sequence[Path], out_dir: Path) -> Path:
    """Write ``out_dir/manifest.json`` for the files ``paths`` of ``tables``
    (:func:`lamarckctl.store.manifest.write_manifest`)."""
    entries = [(path, t.name, len(t.rows)) for t, path in zip(tables, paths, strict=True)]
    return manifest.write_manifest(out_dir, entries)
