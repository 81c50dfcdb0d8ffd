"""Fixtures for the CLI tests of init, run, resume and inspect."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from lamarckctl.config import config_from_mapping, config_to_toml

#: A tiny experiment (see tests/driver): a run takes a few seconds inline.
TINY = {
    "body": {"init_depths": [3, 4], "init_per_depth": 2},
    "evolution": {"mu": 4, "lambda": 4, "n_mutation": 3, "n_crossover": 1, "generations": 2},
    "learning": {"budget": 4, "popsize": 4},
    "episode": {"settle_steps": 20, "active_steps": 100},
}


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture(scope="session")
def tiny_toml(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("config") / "tiny.toml"
    path.write_text(config_to_toml(config_from_mapping(TINY, "test")))
    return path


@pytest.fixture(scope="session")
def finished_store(tmp_path_factory, tiny_toml) -> Path:
    """A store with one finished tiny run (darwin, no novelty, seed 1), driven by the CLI."""
    from lamarckctl.cli.main import app

    path = tmp_path_factory.mktemp("store") / "done.db"
    r = CliRunner()
    res = r.invoke(app, ["--db", str(path), "init", "--config", str(tiny_toml)])
    assert res.exit_code == 0, res.output
    res = r.invoke(
        app,
        ["--db", str(path), "run", "--inheritance", "darwin", "--seed", "1", "--backend", "inline"],
    )
    assert res.exit_code == 0, res.output
    return path
