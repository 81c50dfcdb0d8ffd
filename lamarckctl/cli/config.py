"""``lamarckctl config show``: every key of a resolved config, and where it departs from SPEC."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.options import CONFIG, JSON, PRESET

__all__ = ["app", "show"]

app = LamarckTyper(help="Look at experiment configs without a store.", no_args_is_help=True)


def _flat(data: dict[str, Any]) -> dict[str, Any]:
    """``{"section.key": value}`` of a config's JSON form."""
    return {f"{section}.{key}": v for section, keys in data.items() for key, v in keys.items()}


@app.command("show")
def show(
    config: Path | None = CONFIG,
    preset: str | None = PRESET,
    changed: bool = typer.Option(
        False, "--changed", help="Only the keys whose value is not the specification's default."
    ),
    as_json: bool = JSON,
) -> None:
    """List every key of the config a preset (and a config file) resolve to.

    Columns: the key, its value, the specification's default (the paper text's rule) and, for
    the rules of the authors' code (SPEC §12.1, the `code` presets), what the code does.
    """
    from lamarckctl.cli.console import out, print_json, print_table, table
    from lamarckctl.config import ExperimentConfig, load_config
    from lamarckctl.regime import CODE_RULES

    cfg = load_config(config, preset or "paper")
    values = _flat(cfg.to_dict())
    defaults = _flat(ExperimentConfig().to_dict())
    code = {rule.key: rule for rule in CODE_RULES}
    keys = [k for k in values if not changed or values[k] != defaults[k]]
    if as_json:
        print_json(
            {
                k: {
                    "value": values[k],
                    "default": defaults[k],
                    **({"code": code[k].value, "code_rule": code[k].code} if k in code else {}),
                }
                for k in keys
            }
        )
        return
    t = table(["key", "value", "default", "authors' code"])
    for k in keys:
        rule = code.get(k)
        t.add_row(
            k,
            _text(values[k]),
            _text(defaults[k]),
            "" if rule is None else f"{_text(rule.value)}: {rule.code}",
        )
    print_table(t)
    if not keys:
        out.print("every key has the specification's default", markup=False)


def _text(value: Any) -> str:
    if value is None:
        return "(unset)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return str(value)
