"""``lamarckctl init``: create a store and an experiment, or write a commented config file."""

from __future__ import annotations

from pathlib import Path

import typer

from lamarckctl.cli.options import CONFIG, FORCE, JSON, PHYSICS, PRESET
from lamarckctl.errors import ConfigError

__all__ = ["init"]


def init(
    ctx: typer.Context,
    config: Path | None = CONFIG,
    preset: str | None = PRESET,
    name: str | None = typer.Option(
        None,
        "--name",
        help="The experiment's name; default: the preset's name, or the config file's stem.",
        show_default=False,
    ),
    write_config: Path | None = typer.Option(
        None,
        "--write-config",
        help="Write the (preset's) config as commented TOML to this file and exit; no store.",
        dir_okay=False,
        show_default=False,
    ),
    physics: str | None = PHYSICS,
    force: bool = FORCE,
    as_json: bool = JSON,
) -> None:
    """Create the store (at the schema head) with one experiment and its resolved config.

    An existing store gets one more experiment (names are unique). With --write-config, write
    a commented config file to edit and pass back with --config. Prints what one run of the
    config will cost: lifetimes, physics steps and store size (upper bounds).
    """
    from lamarckctl.cli.checks import output_file
    from lamarckctl.cli.console import err, out, print_json
    from lamarckctl.cli.options import db_path
    from lamarckctl.config import config_to_toml, load_config, with_physics
    from lamarckctl.store.api import check_experiment_name

    base = preset or "paper"
    cfg = with_physics(load_config(config, base), physics)  # validated before anything is written
    if write_config is not None:
        output_file(write_config, "--write-config", force)
        header = (
            f"lamarckctl experiment config (preset {base}).\n"
            "Every key has the specification's value as its default; presets change only counts\n"
            "(the code presets also select the authors' rules: `lamarckctl config show`).\n"
            "Use it with: lamarckctl init --config FILE"
        )
        write_config.write_text(config_to_toml(cfg, header=header), encoding="utf-8")
        err.print(f"wrote {write_config}", markup=False)
        return

    from lamarckctl.driver.setup import open_store

    path = db_path(ctx)
    if name is None:
        exp_name = config.stem if config is not None and preset is None else base
    else:
        exp_name = name
    try:
        check_experiment_name(exp_name)
    except ConfigError as exc:
        hint = "" if name is not None else " (it comes from the file name; choose one with --name)"
        raise ConfigError(f"{exc}{hint}") from None
    if path.exists():
        from lamarckctl.store.api import Store

        with Store.open(path) as store:
            exp = store.create_experiment(exp_name, cfg.to_dict())
        created = False
    else:
        store, made = open_store(path, create_with=cfg, name=exp_name)
        store.close()
        assert made is not None
        exp, created = made, True
    from lamarckctl.cli.costs import print_projected_cost, projected_cost

    cost = projected_cost(cfg)
    if as_json:
        print_json(
            {
                "store": str(path),
                "created": created,
                "experiment": exp.id,
                "name": exp.name,
                "projected": cost,
            }
        )
        return
    if created:
        err.print(f"created store {path}", markup=False)
    out.print(
        f"experiment {exp.id} {exp.name!r} in {path}: "
        f"{cfg.evolution.mu}+{cfg.evolution.lambda_}, {cfg.evolution.generations} generations, "
        f"{cfg.learning.budget} episodes of {cfg.episode.settle_steps}+"
        f"{cfg.episode.active_steps} steps per lifetime",
        markup=False,
    )
    print_projected_cost(cost)
