"""Generate ``docs/cli.md``, the CLI reference, from the Typer app itself.

``python -m lamarckctl.cli.docgen > docs/cli.md`` (or ``make docs``); a test checks the file is
current, so the reference never drifts from the code.
"""

from __future__ import annotations

from typing import Any

import typer
from typer.core import TyperArgument, TyperOption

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


def render() -> str:
    """The whole reference as Markdown."""
    root = typer.main.get_command(app)
    lines = [
        "# CLI reference",
        "",
        "Generated from the code by `make docs`; do not edit by hand.",
        "Global options (`--db PATH`, env `LAMARCKCTL_DB`; `--version`; `-h/--help`) come before",
        "the command: `lamarckctl --db runs.db inspect runs`.",
        "",
    ]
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
        params = [p for p in cmd.params if not getattr(p, "hidden", False)]
        rows = []
        for p in params:
            if isinstance(p, TyperOption):
                names = ", ".join(f"`{o}`" for o in (*p.opts, *p.secondary_opts))
                rows.append(f"| {names} | {(p.help or '').strip()} |")
            elif isinstance(p, TyperArgument):
                rows.append(f"| `{p.name.upper() if p.name else ''}` | argument |")
        if rows:
            lines.extend(["| option | meaning |", "| --- | --- |", *rows, ""])
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":
    import sys

    sys.stdout.write(render())
