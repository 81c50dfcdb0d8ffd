"""``lamarckctl init``: stores, experiments, config files and their error messages."""

from __future__ import annotations

import tomllib

from lamarckctl.cli.main import app
from lamarckctl.config import load_config
from lamarckctl.store.api import Store


def test_init_creates_the_store_and_an_experiment_with_the_resolved_config(runner, tmp_path):
    db = tmp_path / "x.db"
    res = runner.invoke(app, ["--db", str(db), "init", "--preset", "demo"])
    assert res.exit_code == 0, res.output
    assert "experiment 1 'demo'" in res.stdout
    assert f"created store {db}" in res.stderr
    with Store.open(db, readonly=True) as st:
        (exp,) = st.list_experiments()
        assert exp.name == "demo"
        assert exp.config == load_config(preset="demo").to_dict()


def test_init_on_an_existing_store_adds_an_experiment_and_refuses_a_taken_name(runner, tmp_path):
    db = tmp_path / "x.db"
    assert runner.invoke(app, ["--db", str(db), "init", "--preset", "test"]).exit_code == 0
    res = runner.invoke(app, ["--db", str(db), "init", "--preset", "test", "--name", "b", "--json"])
    assert res.exit_code == 0 and '"name": "b"' in res.stdout
    res = runner.invoke(app, ["--db", str(db), "init", "--preset", "test"])
    assert res.exit_code == 2
    assert res.stderr.strip().startswith("error: an experiment named 'test' already exists")
    assert len(res.stderr.strip().splitlines()) == 1


def test_write_config_writes_commented_toml_that_loads_back(runner, tmp_path):
    out = tmp_path / "exp.toml"
    res = runner.invoke(app, ["init", "--write-config", str(out), "--preset", "test"])
    assert res.exit_code == 0, res.output
    text = out.read_text()
    assert "# population size" in text and "[evolution]" in text
    assert tomllib.loads(text)["evolution"]["lambda"] == 6
    assert load_config(out) == load_config(preset="test")
    again = runner.invoke(app, ["init", "--write-config", str(out)])
    assert again.exit_code == 2 and "exists" in again.stderr


def test_an_unknown_config_key_is_named_and_nothing_is_created(runner, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[evolution]\nmuu = 3\n")
    db = tmp_path / "x.db"
    res = runner.invoke(app, ["--db", str(db), "init", "--config", str(bad)])
    assert res.exit_code == 2
    assert res.stderr.strip() == (
        "error: config: evolution.muu: unknown key; "
        "see `lamarckctl init --write-config` for the valid keys"
    )
    assert not db.exists()


def test_an_invalid_config_value_is_named(runner, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[evolution]\nmu = -3\n")
    res = runner.invoke(app, ["--db", str(tmp_path / "x.db"), "init", "--config", str(bad)])
    assert res.exit_code == 2
    assert res.stderr.strip() == "error: config: evolution.mu: must be > 0, got -3"


def test_an_unknown_preset_is_refused(runner, tmp_path):
    res = runner.invoke(app, ["--db", str(tmp_path / "x.db"), "init", "--preset", "huge"])
    assert res.exit_code == 2
    assert "preset 'huge' is unknown; use one of paper, demo, replication, test" in res.stderr
