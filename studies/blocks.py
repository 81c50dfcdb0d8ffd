"""The generated parts of the studies' write-ups: Markdown between ``<!-- NAME:begin -->`` and
``<!-- NAME:end -->``, written by each study's tables code from its committed files."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["markers", "read_block", "write_block"]


def markers(name: str) -> tuple[str, str]:
    """The two markers of the block ``name``."""
    return f"<!-- {name}:begin -->", f"<!-- {name}:end -->"


def read_block(path: Path, name: str = "tables") -> str | None:
    """The text between the ``name`` markers of ``path`` (None when it has no such block)."""
    begin, end = markers(name)
    doc = path.read_text()
    if begin not in doc or end not in doc:
        return None
    return doc.split(begin, 1)[1].split(end, 1)[0].removeprefix("\n")


def write_block(path: Path, text: str, name: str = "tables") -> int:
    """Replace the part of ``path`` between the ``name`` markers by ``text``: 0, or 2 (and
    nothing written) when the file has no such block."""
    begin, end = markers(name)
    doc = path.read_text()
    if begin not in doc or end not in doc:
        print(f"error: {path} has no {begin} … {end} block", file=sys.stderr)
        return 2
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    path.write_text(head + begin + "\n" + text + end + tail)
    return 0
