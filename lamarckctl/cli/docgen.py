"""Generate ``docs/cli.md``, the CLI reference, from the Typer app itself.

``python -m lamarckctl.cli.docgen > docs/cli.md`` (or ``make docs``); a test checks the file is
current, so the reference never drifts from the code.
"""

from __future__ import annotations

from typing import Any

import typer

from lamarckctl.cli.command import help_records
from lamarckctl.cli.main import app

__all__ = ["iter_commands", "render"]


# Typer ships its own click; groups are recognised by their ``commands`` mapping.
def iter_commands(cmd: Any, path: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], Any]]:
    """Every command of the tree, depth first, groups before their subcommands."""
    out = [(path, cmd)]
    commands = getattr(cmd, "commands", None)
    if commands:
        for name in sorted(commands):
            out.extend(iter_commands(commands[name], (*path, name)))
    return out


def _usage(path: tuple[str, ...], cmd: Any) -> str:
    ctx = typer.Context(cmd, info_name=" ".join(("lamarckctl", *path)))
    return " ".join(cmd.collect_usage_pieces(ctx))


def _cell(text: str) -> str:
    """Text for a Markdown table cell: one line, pipes escaped."""
    return " ".join(text.split()).replace("|", "\\|")


def intro() -> str:
    """The page's introduction: how to read it, and the rules every command follows."""
    from lamarckctl.body import (
        MAX_INPUT_CHARS,
        MAX_INPUT_LEVELS,
        MAX_INPUT_MODULES,
        MAX_RANDOM_DEPTH,
    )
    from lamarckctl.bounds import MAX_SEEDS, MAX_TEXT_CHARS, MAX_WORKERS
    from lamarckctl.cli.command import TRACEBACK_ENV
    from lamarckctl.cli.inspect import MAX_LINEAGE_DEPTH
    from lamarckctl.cli.plot import MAX_DPI, MIN_DPI
    from lamarckctl.cli.render import MAX_FPS, MAX_FRAMES, MAX_SECONDS

    return f"""\
# CLI reference

Generated from the code by `make docs`; do not edit by hand. Each command's section is what its
`--help` says.

Global options (`--db PATH`, env `LAMARCKCTL_DB`; `--version`; `-h/--help`) come before
the command: `lamarckctl --db runs.db inspect runs`.

## Exit codes and errors

Every error is one line on stderr, `error: ...`, never a traceback, and a refused command has
changed nothing:

| code | meaning |
| --- | --- |
| 0 | done |
| 1 | a valid command failed while working: a damaged or foreign store, a failed run, workers \
that went away, a file that could not be written |
| 2 | what was typed is wrong: an unknown or malformed option or argument, a number out of \
bounds, an empty text, a config or body file that is missing, not UTF-8 or invalid, a name or \
id that matches nothing (store, experiment, run, individual), SQL that does not parse or would \
write, an output file that exists (without `--force`) |
| 130 | interrupted (Ctrl-C); `lamarckctl resume` continues |
| 141 | the reader of the output went away (`lamarckctl query … \\| head`); nothing is said |
| 143 | a driver stopped by SIGTERM (as a batch system's time limit sends it); `resume` continues |

An unexpected exception is reported the same way, as an internal error (exit 1);
`{TRACEBACK_ENV}=1` shows its traceback instead.

## Bounds of what can be typed

Every number has a lower and an upper bound, named in the message when it is broken:

| value | bounds |
| --- | --- |
| ids (`--run`, `--individual`, `ID`, `RUN`) | 1 .. 2^63 − 1, the store's integer range |
| seeds (`--seed`, `--seeds`) | 0 .. 2^63 − 1; at most {MAX_SEEDS} seeds a command |
| `--workers`, `--threads`, `--cluster local:N` | 1 .. {MAX_WORKERS} |
| `body random --depth`, config `body.init_depths` | 1 .. {MAX_RANDOM_DEPTH} levels |
| a body read as JSON | at most {MAX_INPUT_MODULES} modules, {MAX_INPUT_LEVELS} levels and \
{MAX_INPUT_CHARS} characters; numbers of at most 20 digits |
| a config file | at most {MAX_TEXT_CHARS} characters of UTF-8; its counts as in \
[config.md](config.md) |
| `inspect lineage --depth` | 1 .. {MAX_LINEAGE_DEPTH} generations |
| `plot --dpi`, `report --dpi` | {MIN_DPI} .. {MAX_DPI} |
| `render` | `--width`/`--height` 16 .. 4096 pixels, `--fps` up to {MAX_FPS:g}, `--seconds` up \
to {MAX_SECONDS:g}, at most {MAX_FRAMES} frames a video |

Text options and arguments are never empty. An output file that exists is written over only
with `--force`; missing directories on the way to an output are created.
"""


def render() -> str:
    """The whole reference as Markdown."""
    root = typer.main.get_command(app)
    lines = intro().splitlines()
    lines.append("")
    for path, cmd in iter_commands(root):
        if not path or cmd.hidden:
            continue
        name = " ".join(("lamarckctl", *path))
        lines.append(f"{'#' * min(len(path) + 1, 4)} `{name}`")
        lines.append("")
        help_text = (cmd.help or "").strip()
        # Typer puts its own "\b" markers in help text; they mean nothing in Markdown.
        help_text = help_text.replace("\b\n", "").replace("\b", "")
        if help_text:
            lines.append(help_text)
            lines.append("")
        lines.append("```")
        lines.append(f"{name} {_usage(path, cmd)}".rstrip())
        lines.append("```")
        lines.append("")
        ctx = typer.Context(cmd, info_name=name, help_option_names=["-h", "--help"])
        arguments, options = help_records(cmd, ctx)
        for title, rows in (("argument", arguments), ("option", options)):
            if rows:
                lines.extend([f"| {title} | meaning |", "| --- | --- |"])
                lines.extend(f"| `{names}` | {_cell(text)} |" for names, text in rows)
                lines.append("")
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":
    import sys

    sys.stdout.write(render())
