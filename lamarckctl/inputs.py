"""Reading the text files users hand in (configs, bodies): bounded, decoded, one-line errors.

Every such file is read the same way: a missing file, a directory, an unreadable file, bytes
that are not UTF-8 and a file longer than its kind allows are each a
:class:`~lamarckctl.errors.ConfigError` naming the file and what to do. The read itself is
bounded, so a device such as ``/dev/zero`` given as a file cannot exhaust memory.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TextIO

from lamarckctl.errors import ConfigError

__all__ = ["read_text"]


def read_text(source: str | Path, what: str, max_chars: int, stdin: TextIO | None = None) -> str:
    """The UTF-8 text of a file, or of stdin when ``source`` is ``-``.

    Args:
        source: a path, or ``-`` for stdin.
        what: what the file should be, for messages ("a body JSON file", "a TOML config").
        max_chars: the most characters read; a longer text is refused.
        stdin: the stream ``-`` reads (default: ``sys.stdin``).

    Raises:
        ConfigError: no such file, a directory, unreadable, not UTF-8, or too long.
    """
    label = str(source)
    if label == "-":
        stream = stdin if stdin is not None else sys.stdin
        try:
            text = stream.read(max_chars + 1)
        except UnicodeDecodeError as exc:
            raise ConfigError(f"stdin: {_not_utf8(exc)}; give {what} in UTF-8") from None
        return _bounded(text, "stdin", what, max_chars)
    path = Path(source)
    if not path.exists():
        raise ConfigError(f"{label}: no such file; give {what}")
    if path.is_dir():
        raise ConfigError(f"{label}: is a directory; give {what}")
    try:
        with path.open("rb") as f:
            data = f.read(4 * max_chars + 4)  # UTF-8 takes at most 4 bytes a character
    except OSError as exc:
        raise ConfigError(f"{label}: cannot read it ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        if len(data) > 4 * max_chars and exc.start >= len(data) - 4:
            text = data[: exc.start].decode("utf-8")  # a character cut by the bound
        else:
            raise ConfigError(f"{label}: {_not_utf8(exc)}; save {what} as UTF-8") from None
    return _bounded(text, label, what, max_chars)


def _not_utf8(exc: UnicodeDecodeError) -> str:
    byte = exc.object[exc.start : exc.start + 1]
    return f"not UTF-8 text (byte 0x{byte.hex() or '??'} at offset {exc.start})"


def _bounded(text: str, label: str, what: str, max_chars: int) -> str:
    if len(text) > max_chars:
        raise ConfigError(f"{label}: longer than {max_chars} characters, the most read for {what}")
    return text
