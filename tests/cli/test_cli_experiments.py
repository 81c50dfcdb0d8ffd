"""Which experiment a command uses: one rule, stated in every help, never silent with a choice."""

from __future__ import annotations

import json
import shutil

import pytest
import typer

from lamarckctl.cli.main import app
from lamarckctl.cli.options import EXPERIMENT_HELP


@pytest.fixture
def two(runner, finished_store, tmp_path):
    """A store with experiment 'tiny' (one done run) and a newer, empty one, 'quick'."""
    path = tmp_path / "two.db"
    shutil.copy2(finished_store, path)
    res = runner.invoke(app, ["--db", str(path), "init", "--preset", "demo", "--name", "quick"])
    assert res.exit_code == 0, res.output
    return path


def _invoke(runner, path, *args):
    res = runner.invoke(app, ["--db", str(path), *args])
    assert res.exit_code == 0, res.output
    return res


def test_inspect_experiments_lists_each_with_its_preset_runs_and_the_default(runner, two):
    rows = json.loads(_invoke(runner, two, "inspect", "experiments", "--json").stdout)
    assert [(r["id"], r["name"], r["runs"], r["default"]) for r in rows] == [
        (1, "tiny", {"done": 1}, False),
        (2, "quick", {}, True),
    ]
    assert rows[1]["preset"] == "demo" and rows[0]["preset"] == "custom"
    assert rows[0]["scale"] == "4+4, 2 gen, 4 episodes of 20+100 steps"
    table = _invoke(runner, two, "inspect", "experiments")
    assert "1 done" in table.stdout and "quick" in table.stdout


def test_inspect_runs_uses_the_newest_experiment_and_says_an_empty_one_was_picked(runner, two):
    res = runner.invoke(app, ["--db", str(two), "inspect", "runs", "--json"])
    assert res.exit_code == 2 and res.stdout == ""  # not an empty list: an error that says why
    assert res.stderr.startswith(
        "error: experiment 'quick' (id 2, the newest) has no runs; start one with "
        "`lamarckctl run -e quick --inheritance darwin` (or --conditions all), or choose 'tiny' "
        "(id 1), which has 1, with --experiment tiny"
    )
    named = _invoke(runner, two, "inspect", "runs", "--experiment", "tiny", "--json")
    assert [(r["experiment"], r["run"]) for r in json.loads(named.stdout)] == [("tiny", 1)]
    assert named.stderr == ""  # named: nothing to say


@pytest.mark.parametrize(
    "command",
    [["stats", "welch"], ["inspect", "best"], ["run", "--inheritance", "darwin", "--dry-run"]],
    ids=" ".join,
)
def test_every_command_says_which_experiment_it_used(runner, two, command):
    res = runner.invoke(app, ["--db", str(two), *command])
    # Reading an experiment without runs is an error; running one (run) starts its first.
    assert res.exit_code == (0 if command[0] == "run" else 2), res.output
    assert "experiment 'quick' (id 2" in res.stderr and "has no runs" in res.stderr
    assert "--experiment tiny" in res.stderr


def test_analysis_output_names_the_experiment(runner, two, tmp_path):
    table = _invoke(runner, two, "stats", "welch", "-e", "tiny")
    assert "experiment 'tiny'" in table.stdout
    data = json.loads(_invoke(runner, two, "stats", "summary", "-e", "1", "--json").stdout)
    assert data["experiment"] == "tiny"
    plot = _invoke(runner, two, "plot", "fitness", "-e", "tiny", "-o", str(tmp_path / "fig"))
    assert "experiment 'tiny'" in plot.stderr
    from PIL import Image

    assert "experiment tiny" in Image.open(tmp_path / "fig" / "fitness.png").info["Title"]


def test_with_one_experiment_there_is_nothing_to_say(runner, finished_store):
    assert _invoke(runner, finished_store, "inspect", "runs").stderr == ""


def _experiment_options(group, prefix: str = ""):
    for name, cmd in group.commands.items():
        for param in cmd.params:  # a group's own options too (`run` starts runs)
            if "--experiment" in getattr(param, "opts", ()):
                yield f"{prefix}{name}", param
        if hasattr(cmd, "commands"):  # a group (typer carries its own click)
            yield from _experiment_options(cmd, f"{prefix}{name} ")


def test_every_experiment_option_states_the_same_rule():
    found = dict(_experiment_options(typer.main.get_command(app)))
    assert {"run", "inspect runs", "inspect best", "stats welch", "plot all", "report"} <= set(
        found
    )
    assert {p.help for p in found.values()} == {EXPERIMENT_HELP}
    assert "default: the newest experiment" in EXPERIMENT_HELP
