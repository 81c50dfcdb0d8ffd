"""Options shared by the commands (init, run, resume, inspect, the analyses), defined once."""

from __future__ import annotations

import typer

__all__ = [
    "EXPERIMENT",
    "EXPERIMENT_HELP",
    "JSON",
    "PRESET",
    "CONFIG",
    "WORKERS",
    "BACKEND",
    "DRY_RUN",
    "CLUSTER",
    "preset_help",
]


def preset_help() -> str:
    from lamarckctl.presets import PRESET_HELP

    return "; ".join(f"{k}: {v}" for k, v in PRESET_HELP.items())


#: The one rule for the default experiment (lamarckctl.store.choice), as every command states it.
EXPERIMENT_HELP = (
    "Experiment name or id (default: the newest experiment; for run with --preset/--config, "
    "the newest with that config). With several, the command says which it used; "
    "`inspect experiments` lists them."
)
EXPERIMENT = typer.Option(None, "--experiment", "-e", help=EXPERIMENT_HELP)
JSON = typer.Option(False, "--json", help="Print JSON instead of a table.")
PRESET = typer.Option(
    None,
    "--preset",
    help=(
        "Config preset: paper (the paper's scale), demo (minutes on 2 cores), replication "
        "(the replication study, about 2 hours on 2 cores) or test (seconds)."
    ),
    show_default=False,
)
CONFIG = typer.Option(
    None,
    "--config",
    help="A TOML config file; its keys override the preset's (see `init --write-config`).",
    exists=False,
    dir_okay=False,
    show_default=False,
)
WORKERS = typer.Option(
    None,
    "--workers",
    "-j",
    help="Worker processes (default: the config's workers.n_workers, else one per core).",
    show_default=False,
)
BACKEND = typer.Option(
    None,
    "--backend",
    help="Where lifetimes run: process (a local pool, default) or inline (this process).",
    show_default=False,
)
DRY_RUN = typer.Option(False, "--dry-run", help="Show what would run; change nothing.")
CLUSTER = typer.Option(
    None,
    "--cluster",
    help="Run lifetimes on Dask: local:N (N local worker processes), a scheduler address "
    "tcp://HOST:8786, or a scheduler file PATH.json. Needs the dask extra.",
    show_default=False,
)
