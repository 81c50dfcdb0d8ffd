"""``lamarckctl config show``, and the code presets from the command line."""

from __future__ import annotations

import json

from lamarckctl.cli.main import app
from lamarckctl.config import ExperimentConfig
from lamarckctl.regime import CODE_RULES


def test_config_show_lists_every_key_with_its_default_and_the_codes_rule(runner):
    res = runner.invoke(app, ["config", "show", "--preset", "code", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    keys = {f"{s}.{k}" for s, v in ExperimentConfig().to_dict().items() for k in v}
    assert set(data) == keys
    for rule in CODE_RULES:
        assert data[rule.key]["value"] == rule.value == data[rule.key]["code"]
        assert data[rule.key]["default"] != rule.value


def test_config_show_changed_lists_only_what_the_preset_changes(runner):
    res = runner.invoke(app, ["config", "show", "--preset", "test", "--changed", "--json"])
    assert res.exit_code == 0, res.output
    assert "learning.budget" in json.loads(res.stdout)
    assert "learning.first_candidate" not in json.loads(res.stdout)
    table = runner.invoke(app, ["config", "show", "--preset", "replication-code", "--changed"])
    assert table.exit_code == 0 and "inheritance.correspondence" in table.stdout


def test_config_show_refuses_an_unknown_preset_in_one_line(runner):
    res = runner.invoke(app, ["config", "show", "--preset", "huge"])
    assert res.exit_code != 0
    assert "preset 'huge' is unknown" in res.output and len(res.output.strip().splitlines()) == 1


def test_a_code_regime_run_starts_and_finishes(runner, tmp_path):
    db = str(tmp_path / "code.db")
    args = ["--db", db, "run", "--preset", "test-code", "--inheritance", "lamarck", "--seed", "1"]
    dry = runner.invoke(app, [*args, "--dry-run"])
    assert dry.exit_code == 0, dry.output
    res = runner.invoke(app, [*args, "--backend", "inline"])
    assert res.exit_code == 0, res.output
    from lamarckctl.store.api import Store

    with Store.open(db, readonly=True) as st:
        (exp,) = st.list_experiments()
        assert exp.config["learning"]["first_candidate"] == "lineage"
        assert [r.status.value for r in st.list_runs()] == ["done"]
