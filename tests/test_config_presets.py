"""The experiment config: SPEC defaults, presets that change only counts, TOML, key-named errors."""

from __future__ import annotations

import tomllib

import pytest
from pydantic import ValidationError

from lamarckctl.config import (
    ExperimentConfig,
    config_from_json,
    config_from_mapping,
    config_to_toml,
    load_config,
)
from lamarckctl.errors import ConfigError
from lamarckctl.presets import PRESETS
from lamarckctl.store.codecs import COV_CODECS, DEFAULT_COV_CODEC

#: Keys that count things: the only ones a preset may change (SPEC §10).
COUNT_KEYS = {
    ("body", "init_per_depth"),
    ("evolution", "mu"),
    ("evolution", "lambda"),
    ("evolution", "n_mutation"),
    ("evolution", "n_crossover"),
    ("evolution", "generations"),
    ("learning", "budget"),
    ("learning", "popsize"),
    ("episode", "settle_steps"),
    ("episode", "active_steps"),
}
#: Keys a preset may also set because they never change what a run computes: what the store
#: keeps (a driver test checks every retention policy inherits the same states).
NEUTRAL_KEYS = {("store", "covariance")}


def test_the_defaults_are_the_specification():
    c = ExperimentConfig()
    assert c.body.init_depths == (2, 3, 4) and c.body.init_per_depth == 10
    ev = c.evolution
    assert (ev.mu, ev.lambda_, ev.n_mutation, ev.n_crossover) == (30, 30, 24, 6)
    assert (ev.generations, ev.tournament_size) == (50, 3)
    le = c.learning
    assert (le.budget, le.popsize, le.sigma0) == (1000, 20, 0.5)
    assert (le.engine, le.eig, le.start_mean) == ("fast", "lazy", "zero")
    ep = c.episode
    assert (ep.settle_steps, ep.active_steps, ep.control_every) == (2500, 15000, 100)
    assert (ep.clearance_m, ep.contact_limit, ep.contact_cost) == (0.01, 200, 0.005)
    assert ep.joint_velocity_inputs is False
    assert c.novelty.k == 1
    assert c.store.covariance == "all" and c.store.codec == DEFAULT_COV_CODEC
    assert c.workers.backend == "process" and c.workers.n_workers is None
    assert c.n_individuals == 1530
    assert load_config() == c


def test_the_codecs_are_those_the_store_knows():
    allowed = ExperimentConfig.model_fields["store"].annotation.model_fields["codec"].annotation
    assert set(allowed.__args__) == set(COV_CODECS)


@pytest.mark.parametrize("name", ["demo", "replication", "test"])
def test_presets_change_only_counts(name):
    paper, other = load_config(preset="paper").to_dict(), load_config(preset=name).to_dict()
    changed = {
        (section, key)
        for section, values in paper.items()
        for key, value in values.items()
        if other[section][key] != value
    }
    assert changed and changed <= COUNT_KEYS | NEUTRAL_KEYS
    assert changed & COUNT_KEYS
    assert PRESETS["paper"] == {}


def test_the_selection_rule_defaults_to_viable_first():
    for name in PRESETS:
        assert load_config(preset=name).evolution.nonviable == "last"


def test_the_episode_section_is_what_the_simulator_runs():
    from lamarckctl.config import EpisodeSettings

    episode = ExperimentConfig().episode
    assert type(episode) is EpisodeSettings and episode == EpisodeSettings()
    # SPEC §4: 5 s of settling and 30 s under a 5 Hz controller, at 0.002 s a step.
    assert (episode.steps_per_episode, episode.n_updates) == (17500, 150)
    with pytest.raises(ValidationError):
        EpisodeSettings(control_every=0)


@pytest.mark.parametrize("name", list(PRESETS))
def test_toml_and_json_round_trip(name, tmp_path):
    cfg = load_config(preset=name)
    text = config_to_toml(cfg, header="a header\nof two lines")
    assert text.startswith("# a header\n# of two lines\n")
    path = tmp_path / "c.toml"
    path.write_text(text)
    assert load_config(path) == cfg  # over paper: every key is in the file
    assert tomllib.loads(text)["evolution"]["lambda"] == cfg.evolution.lambda_
    assert config_from_json(cfg.to_dict()) == cfg


def test_a_file_overrides_only_its_keys(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[learning]\nbudget = 60\n")
    cfg = load_config(path, preset="demo")
    assert cfg.learning.budget == 60 and cfg.learning.popsize == 8
    assert cfg.evolution == load_config(preset="demo").evolution


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"evolution": {"mu": -3}}, "config: evolution.mu: must be > 0, got -3"),
        ({"evolution": {"muu": 3}}, "config: evolution.muu: unknown key"),
        ({"colour": {}}, "config: colour: unknown key"),
        ({"learning": {"engine": "x"}}, "config: learning.engine: must be 'fast' or 'cmaes'"),
        (
            {"evolution": {"n_mutation": 20}},
            "config: evolution.n_crossover: n_mutation + n_crossover must equal lambda (30)",
        ),
        ({"evolution": {"mu": 12}}, "config: body.init_per_depth: len(init_depths)"),
        ({"learning": {"budget": 10}}, "config: learning.budget: must be >= popsize (20)"),
        ({"learning": {"sigma0": 0}}, "config: learning.sigma0: must be > 0"),
        (
            {"learning": {"budget": 30, "popsize": 3}},
            "config: learning.popsize: must be >= 4, got 3",
        ),
        (
            {"body": {"init_depths": [0, 3]}},
            "config: body.init_depths: every depth must be 1..12 levels, got 0",
        ),
        ({"workers": {"n_workers": 0}}, "config: workers.n_workers: must be > 0, got 0"),
        (
            {"learning": {"budget": "many"}},
            "config: learning.budget: must be an integer, got 'many'",
        ),
        (
            {"evolution": {"tournament_size": 40}},
            "config: evolution.tournament_size: must be <= mu",
        ),
    ],
)
def test_errors_name_the_key(data, message):
    with pytest.raises(ConfigError) as info:
        config_from_mapping(data)
    assert str(info.value).startswith(message)
    assert "\n" not in str(info.value)


def test_bad_files_are_config_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[evolution\nmu = 3")
    with pytest.raises(ConfigError, match="is not valid TOML"):
        load_config(bad)
    with pytest.raises(ConfigError, match="missing.toml: no such file"):
        load_config(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="preset 'huge' is unknown"):
        load_config(preset="huge")


def test_configs_are_frozen_values():
    cfg = ExperimentConfig()
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        cfg.evolution.mu = 3  # type: ignore[misc]
    assert cfg == ExperimentConfig() and hash(cfg.evolution) == hash(ExperimentConfig().evolution)


def test_the_smallest_popsize_is_the_learners():
    from lamarckctl.config import LearningSettings
    from lamarckctl.learn.params import MIN_POPSIZE

    assert LearningSettings(budget=MIN_POPSIZE, popsize=MIN_POPSIZE).popsize == MIN_POPSIZE
    with pytest.raises(ValueError, match="popsize"):
        LearningSettings(budget=MIN_POPSIZE, popsize=MIN_POPSIZE - 1)


def test_setting_the_physics_of_a_stored_config_todays_rules_refuse_is_a_config_error():
    # `run --physics` on an experiment whose stored config today's validation refuses says so
    # in one line (ConfigError), not with a pydantic traceback.
    from lamarckctl.config import read_stored_config, with_physics
    from lamarckctl.errors import ConfigError

    data = config_from_mapping({}, "test").to_dict()
    data["evolution"]["tournament_size"] = data["evolution"]["mu"] + 1
    stored = read_stored_config(data)
    assert stored.problem is not None
    with pytest.raises(ConfigError, match="tournament_size"):
        with_physics(stored.config, "mujoco")
