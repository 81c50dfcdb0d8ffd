"""An export folder's manifest: each file's rows and SHA-256, written after the files.

``lamarckctl export`` writes ``manifest.json`` beside the tables it wrote; ``db import`` checks
the files it reads against it, so a file changed or cut after the export — even exactly at a
line end, which CSV alone cannot show — is refused. Line ends do not count: CSV rows end in
``\\r\\n``, and a repository may store them as ``\\n`` (git's ``core.autocrlf``), which
changes no value.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path

from lamarckctl.errors import ConfigError

__all__ = ["MANIFEST", "check_manifest", "file_digest", "write_manifest"]

#: The file beside an export's tables that records each one's rows and SHA-256.
MANIFEST = "manifest.json"


def file_digest(path: Path) -> str:
    """The SHA-256 of a file's bytes with ``\\r\\n`` read as ``\\n``, as hex."""
    return hashlib.sha256(path.read_bytes().replace(b"\r\n", b"\n")).hexdigest()


def write_manifest(folder: Path, files: Sequence[tuple[Path, str, int]]) -> Path:
    """Write ``folder/manifest.json`` for ``files`` (path, table, rows), through a temporary
    file renamed into place.

    Raises:
        ConfigError: the folder cannot be written.
    """
    entries = {
        path.name: {"table": table, "rows": rows, "sha256": file_digest(path)}
        for path, table, rows in files
    }
    text = json.dumps({"written_by": "lamarckctl export", "files": entries}, indent=2) + "\n"
    target, part = folder / MANIFEST, folder / f".{MANIFEST}.part"
    try:
        part.write_text(text, encoding="utf-8")
        part.replace(target)
    except OSError as exc:
        raise ConfigError(f"cannot write into {folder}: {exc.strerror or exc}") from None
    return target


def check_manifest(folder: Path, names: Sequence[str]) -> None:
    """Check the files ``names`` of ``folder`` against its manifest, where it has one.

    Raises:
        ConfigError: a damaged manifest, a file it does not list, or one whose digest differs.
    """
    path = folder / MANIFEST
    if not path.exists():
        return
    try:
        files = json.loads(path.read_text(encoding="utf-8"))["files"]
        recorded = {name: (int(f["rows"]), str(f["sha256"])) for name, f in files.items()}
    except (ValueError, KeyError, TypeError, AttributeError):
        raise ConfigError(
            f"{path} is damaged (not the manifest export writes); export again"
        ) from None
    for name in names:
        if name not in recorded:
            raise ConfigError(f"{folder / name} is not in {path}: it was added after the export")
        rows, digest = recorded[name]
        if file_digest(folder / name) != digest:
            raise ConfigError(
                f"{folder / name} is not the file the export wrote ({MANIFEST} records {rows} "
                "rows and another SHA-256): it was changed or cut since; export again"
            )
