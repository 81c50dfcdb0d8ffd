"""``--physics``: the warp engine is refused, in one line naming the extra, where it is missing."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from lamarckctl.cli.main import app
from lamarckctl.sim import physics

runner = CliRunner()
EXTRA = "pip install 'lamarckctl[gpu]'"


@pytest.fixture
def no_warp(monkeypatch: pytest.MonkeyPatch) -> None:
    """As in an installation without the gpu extra."""
    monkeypatch.setattr(physics, "warp_installed", lambda: False)


def _one_line_error(result, fragment: str) -> None:
    assert result.exit_code != 0, result.output
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], lines
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["learn", "gecko", "--physics", "warp", "--budget", "8", "--popsize", "4"],
        ["bench", "learn", "--physics", "warp", "--quick"],
        ["init", "--preset", "test", "--physics", "warp"],
        ["run", "--preset", "test", "--physics", "warp", "--inheritance", "darwin", "--seed", "1"],
        ["fingerprint", "--physics", "warp"],
    ],
)
def test_warp_without_the_extra_is_refused_naming_it(no_warp, tmp_path, args) -> None:
    result = runner.invoke(app, ["--db", str(tmp_path / "x.db"), *args])
    _one_line_error(result, EXTRA)
    assert not (tmp_path / "x.db").exists()  # refused before anything was written


def test_an_unknown_engine_is_refused() -> None:
    result = runner.invoke(app, ["learn", "gecko", "--physics", "bullet"])
    _one_line_error(result, "--physics: must be one of mujoco, warp, got 'bullet'")


def test_a_stored_config_without_the_key_runs_on_the_c_engine() -> None:
    from lamarckctl.config import config_from_json, load_config, read_stored_config

    old = load_config(None, "test").to_dict()
    del old["episode"]["physics"]  # a config stored before the key existed
    assert config_from_json(old).episode.physics == "mujoco"
    assert read_stored_config(old).problem is None
