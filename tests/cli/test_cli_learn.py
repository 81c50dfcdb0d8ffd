"""``lamarckctl learn``: one lifetime on a real body (short episodes), JSON, table and errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("lamarckctl.sim.episode")

from lamarckctl.body import Body, Face, ModuleType, Node  # noqa: E402
from lamarckctl.body.examples import example  # noqa: E402
from lamarckctl.cli.main import app  # noqa: E402

runner = CliRunner()
SHORT = ["--settle-steps", "100", "--active-steps", "300"]


def run(*args: str, stdin: str | None = None):
    return runner.invoke(app, ["learn", *args], input=stdin)


def assert_one_line_error(result, fragment: str, code: int = 2) -> None:
    assert result.exit_code == code, result.output
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], lines
    assert "Traceback" not in result.stderr


def test_json_report_of_a_tiny_lifetime() -> None:
    result = run("gecko", "--budget", "30", "--popsize", "10", "--seed", "3", "--json", *SHORT)
    assert result.exit_code == 0, result.output
    rep = json.loads(result.stdout)
    assert rep["n_hinges"] == 6 and rep["n_params"] == 1392 + 65 * 6
    assert rep["generations"] == 3 and rep["n_evals"] == 30
    assert len(rep["curve_best"]) == len(rep["curve_mean"]) == 3
    assert rep["fitness"] >= rep["initial_fitness"]
    assert rep["fitness"] == max([rep["initial_fitness"], *rep["curve_best"]])
    assert rep["engine"] == "fast" and rep["eig_mode"] == "lazy"
    assert rep["cma_time_s"] >= 0 and rep["eval_time_s"] > 0
    # The same seed gives the same lifetime; another seed another one.
    again = json.loads(run("gecko", "--budget", "30", "--popsize", "10", "--seed", "3",
                           "--json", *SHORT).stdout)  # fmt: skip
    assert again["curve_best"] == rep["curve_best"]
    other = json.loads(run("gecko", "--budget", "30", "--popsize", "10", "--seed", "4",
                           "--json", *SHORT).stdout)  # fmt: skip
    assert other["curve_best"] != rep["curve_best"]


def test_table_output_from_a_file(tmp_path) -> None:
    path = tmp_path / "spider.json"
    path.write_text(example("spider").to_json())
    result = run(str(path), "--budget", "8", "--popsize", "4", *SHORT)
    assert result.exit_code == 0, result.output
    assert "8 hinges, 1912 parameters" in result.stdout
    assert "initial fitness" in result.stdout and "generation" in result.stdout
    assert len([ln for ln in result.stdout.splitlines() if ln.split()[:1] in (["1"], ["2"])]) == 2


def test_random_start_changes_the_initial_fitness() -> None:
    zero = json.loads(run("snake", "--budget", "4", "--popsize", "4", "--json", *SHORT).stdout)
    rand = json.loads(run("snake", "--budget", "4", "--popsize", "4", "--json", "--random-start",
                          *SHORT).stdout)  # fmt: skip
    # With mean 0 the controller outputs 0 and the body barely moves; a random mean moves it.
    assert abs(zero["initial_fitness"]) < 0.05
    assert rand["initial_fitness"] != zero["initial_fitness"]


def test_non_viable_body_is_a_one_line_error() -> None:
    weak = Body(Node(ModuleType.CORE, 0, ((Face.FRONT, Node(ModuleType.HINGE)),)))
    assert_one_line_error(run("-", *SHORT, stdin=weak.to_json()), "needs at least 4")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["no-such-body"], "no such file or example body"),
        (["gecko", "--engine", "pycma"], "--engine: must be 'fast' or 'cmaes', got 'pycma'"),
        (["gecko", "--eig", "never"], "--eig: must be 'lazy' or 'every', got 'never'"),
        (["gecko", "--popsize", "3"], "--popsize: must be >= 4, got 3"),
        (["gecko", "--budget", "-5"], "--budget: must be > 0, got -5"),
        (["gecko", "--budget", "0"], "--budget: must be > 0, got 0"),
        (["gecko", "--seed", "-1"], "--seed: must be 0..9223372036854775807, got -1"),
        (["gecko", "--active-steps", "0"], "--active-steps: must be > 0, got 0"),
    ],
)
def test_bad_arguments_are_one_line_errors(args, fragment) -> None:
    assert_one_line_error(run(*args), fragment)


def test_a_tiny_budget_improves_on_the_initial_fitness_of_the_gecko() -> None:
    # Short episodes: the start mean 0 holds still (fitness ~ 0); learning finds motion.
    from lamarckctl.config import EpisodeSettings
    from lamarckctl.learn import default_state, learn
    from lamarckctl.seeding import Purpose, rng_for
    from lamarckctl.sim.episode import EpisodeRunner

    ep = EpisodeRunner(example("gecko"), EpisodeSettings(settle_steps=200, active_steps=1000))
    res = learn(ep, default_state(ep.n_params), rng=rng_for(0, 0, 0, Purpose.LEARNING),
                budget=60, popsize=20)  # fmt: skip
    assert res.fitness > res.initial_fitness + 0.01
    assert res.improved and np.all(np.isfinite(res.curve_best))
    assert ep(res.best_params[None])[0] == res.fitness  # episodes are deterministic


@pytest.mark.slow
def test_a_tiny_budget_improves_on_the_initial_fitness_with_full_episodes() -> None:
    result = run("gecko", "--budget", "100", "--seed", "1", "--json")
    assert result.exit_code == 0, result.output
    rep = json.loads(result.stdout)
    assert rep["fitness"] > rep["initial_fitness"] + 0.01
    assert rep["curve_best"][-1] > rep["initial_fitness"]


def test_the_learn_options_default_to_the_config_defaults() -> None:
    # cli.learn writes the defaults out (building the CLI does not import the config models).
    from lamarckctl.cli import learn as learn_cli
    from lamarckctl.config import EpisodeSettings, LearningSettings

    for spec, settings in ((learn_cli._LEARNING, LearningSettings()),
                           (learn_cli._EPISODE, EpisodeSettings())):  # fmt: skip
        for key, value in vars(spec).items():
            assert getattr(settings, key) == value, key
