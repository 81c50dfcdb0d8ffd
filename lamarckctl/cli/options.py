"""The store path and the options shared by the commands, defined once.

This module imports no command module, so every command module can import it at import time
(and be imported alone); :mod:`lamarckctl.cli.main` registers the commands.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import typer

from lamarckctl.bounds import MAX_WORKERS
from lamarckctl.cli.checks import bounded

__all__ = [
    "DEFAULT_DB",
    "DB",
    "db_path",
    "EXPERIMENT",
    "EXPERIMENT_HELP",
    "JSON",
    "JSON_RESULTS",
    "PRESET",
    "CONFIG",
    "WORKERS",
    "BACKEND",
    "DRY_RUN",
    "CLUSTER",
    "FORCE",
    "SHOWN",
    "UNFINISHED",
    "preset_option",
    "preset_help",
]


#: The store a command uses when neither ``--db`` nor ``LAMARCKCTL_DB`` names one.
DEFAULT_DB = "lamarckctl.db"

DB = typer.Option(
    Path(DEFAULT_DB),
    "--db",
    envvar="LAMARCKCTL_DB",
    help="The experiment store (a SQLite file).",
    show_default=True,
    show_envvar=True,
)


def db_path(ctx: typer.Context) -> Path:
    """The store path chosen with the global ``--db`` option (or ``LAMARCKCTL_DB``)."""
    root = ctx.find_root()
    obj = root.obj or {}
    return Path(obj.get("db", os.environ.get("LAMARCKCTL_DB", DEFAULT_DB)))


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
#: ``--json`` of the benchmarks.
JSON_RESULTS = typer.Option(False, "--json", help="Print the results as JSON.")
UNFINISHED = typer.Option(
    False,
    "--include-unfinished",
    help="Also analyse runs that are not done, using their last committed generation.",
)


def preset_option(default: str = "paper") -> Any:
    """``--preset``, with what it defaults to in the command at hand."""
    return typer.Option(
        None,
        "--preset",
        help="Config preset: paper (the paper's scale), demo (minutes on 2 cores), replication "
        "(the replication study, about 2 hours on 2 cores), test (seconds), code, "
        "replication-code and test-code (the authors' code's rules, SPEC §12.1, at the "
        f"paper's, the replication's and the test counts; see `config show`); default: {default}.",
        show_default=False,
    )


PRESET = preset_option()
PHYSICS = typer.Option(
    None,
    "--physics",
    help="Physics engine of the episodes (config key episode.physics): mujoco (MuJoCo's C "
    "engine, the default) or warp (MuJoCo Warp, float32, on a GPU or Warp's CPU device; "
    "pip install 'lamarckctl[gpu]').",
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
    help="Worker processes; default: the config's workers.n_workers, else one per core.",
    show_default=False,
    callback=bounded(1, MAX_WORKERS, "processes"),
)
BACKEND = typer.Option(
    None,
    "--backend",
    help="Where lifetimes run: process (a local pool) or inline (this process); default: the "
    "config's workers.backend (process).",
    show_default=False,
)
DRY_RUN = typer.Option(False, "--dry-run", help="Show what would run; change nothing.")
FORCE = typer.Option(False, "--force", help="Write over output files that exist.")
#: The conditions the analysis commands show (``lamarckctl.conditions.parse_conditions``).
SHOWN = typer.Option(
    None,
    "--conditions",
    help="Show these conditions, in this order: a condition such as lamarck-gated,novelty or a "
    "set (all: the paper's four; modes; every; SET,novelty) (repeatable). Default: the paper's "
    "four, then every other condition with analysed runs.",
    show_default=False,
)
CLUSTER = typer.Option(
    None,
    "--cluster",
    help="Run lifetimes on Dask: local:N (N local worker processes), slurm:N (N SLURM worker "
    "jobs; needs the slurm extra), a scheduler address tcp://HOST:8786, or a scheduler file "
    "PATH.json. Needs the dask extra.",
    show_default=False,
)
