"""The ``lamarckctl`` command: the Typer app, global options and error handling.

Every command group lives in its own module of :mod:`lamarckctl.cli` and is registered here.
Heavy imports (mujoco, matplotlib, the store) happen inside the commands so ``--help`` is fast.
Every error becomes one line on stderr and an exit code: 2 for what the user typed wrong, 1 for a
command that failed while working, 130 for Ctrl-C, 143 for a driver stopped by SIGTERM
(:mod:`lamarckctl.cli.command`).
"""

from __future__ import annotations

from pathlib import Path

import typer

from lamarckctl import __version__
from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.options import DB

__all__ = ["app", "main"]


app = LamarckTyper(
    name="lamarckctl",
    help="Evolve modular robots that learn: Darwinian or Lamarckian, with or without novelty.",
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"lamarckctl {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    ctx: typer.Context,
    db: Path = DB,
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Show the version and exit."
    ),
) -> None:
    """Evolve modular robots that learn: Darwinian or Lamarckian, with or without novelty."""
    ctx.obj = {"db": db}


# -- command groups (each module defines `app` or registers commands) ---------------------------
def _register() -> None:
    from lamarckctl.cli import bench as bench_cli
    from lamarckctl.cli import body as body_cli
    from lamarckctl.cli import config as config_cli
    from lamarckctl.cli import db as db_cli
    from lamarckctl.cli import experiment as experiment_cli
    from lamarckctl.cli import export as export_cli
    from lamarckctl.cli import init as init_cli
    from lamarckctl.cli import inspect as inspect_cli
    from lamarckctl.cli import learn as learn_cli
    from lamarckctl.cli import machine as machine_cli
    from lamarckctl.cli import plot as plot_cli
    from lamarckctl.cli import query as query_cli
    from lamarckctl.cli import render as render_cli
    from lamarckctl.cli import report as report_cli
    from lamarckctl.cli import run as run_cli
    from lamarckctl.cli import runs as runs_cli
    from lamarckctl.cli import stats as stats_cli

    app.add_typer(body_cli.app, name="body")
    app.add_typer(bench_cli.app, name="bench")
    app.add_typer(config_cli.app, name="config")
    app.add_typer(db_cli.app, name="db")
    app.add_typer(experiment_cli.app, name="experiment")
    app.command("init")(init_cli.init)
    # `run` starts runs, and its subcommands act on runs that exist (`run rm 3`).
    run_app = LamarckTyper(no_args_is_help=False, subcommand_metavar="[COMMAND [ARGS]...]")
    run_app.callback(invoke_without_command=True)(run_cli.run)
    runs_cli.register(run_app)
    app.add_typer(run_app, name="run")
    app.command("resume")(run_cli.resume)
    app.command("learn")(learn_cli.learn)
    app.command("fingerprint")(machine_cli.fingerprint)
    app.add_typer(inspect_cli.app, name="inspect")
    app.command("query")(query_cli.query)
    app.add_typer(stats_cli.app, name="stats")
    app.add_typer(plot_cli.app, name="plot")
    app.command("report")(report_cli.report)
    app.command("render")(render_cli.render)
    app.command("export")(export_cli.export)


_register()


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":
    main()
