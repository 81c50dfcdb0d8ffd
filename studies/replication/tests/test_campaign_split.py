"""studies/replication/replicate.sh split by seed: a store per seed, each seed's export committed,
and the study's files from the seed folders equal to those of one store that ran every seed.

Run at the `test` preset (seconds per lifetime), two seeds: about two minutes, so slow-marked.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
HERE = ROOT / "studies" / "replication"
SCRIPT = HERE / "replicate.sh"


def _env() -> dict[str, str]:
    bin_dir = Path(sys.executable).parent
    return {
        **os.environ,
        "PRESET": "test",
        "LAMARCKCTL": str(bin_dir / "lamarckctl"),
        "PYTHON": sys.executable,
        "PYTHONPATH": str(ROOT),
    }


def _lamarckctl(db: Path, *args: str) -> str:
    cmd = [sys.executable, "-m", "lamarckctl", "--db", str(db), *args]
    return subprocess.run(
        cmd, check=True, capture_output=True, text=True, env=_env(), cwd=ROOT
    ).stdout


@pytest.mark.slow
@pytest.mark.timeout(1200)
def test_a_campaign_split_by_seed_gives_the_files_of_one_store(tmp_path):
    out, stores = tmp_path / "out", tmp_path / "stores"
    first = subprocess.run(
        ["bash", str(SCRIPT), str(stores), "1,2", str(out)],
        env=_env(), cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert first.returncode == 0, first.stderr
    for seed in (1, 2):
        folder = out / "seeds" / f"seed-{seed}"
        assert (folder / "test" / "individual.csv").exists()
        assert (folder / "inherited.csv").exists()
        assert json.loads((folder / "machine.json").read_text())["key"]
    assert not list((out / "seeds").glob(".*"))  # no partial folder left behind

    # The same seeds in one store, the script's first form.
    whole = tmp_path / "whole.db"
    _lamarckctl(whole, "init", "--preset", "test", "--name", "test")
    _lamarckctl(whole, "run", "--conditions", "all", "--seeds", "1-2", "--preset", "test")
    summary = _lamarckctl(whole, "stats", "summary", "--experiment", "test", "--conditions",
                          "all", "--json")  # fmt: skip
    assert json.loads((out / "summary.json").read_text()) == json.loads(summary)
    runs_sql = (HERE / "runs.sql").read_text()
    rows = _lamarckctl(whole, "query", "--csv", "--param", "experiment=test", "--param",
                       "paper_only=1", "--", runs_sql)  # fmt: skip
    untimed = ("core_s", "elapsed_s")

    def _untimed(rows_csv: str) -> list[dict[str, str]]:
        return [
            {k: v for k, v in r.items() if k not in untimed}
            for r in csv.DictReader(rows_csv.splitlines())
        ]

    assert _untimed((out / "runs.csv").read_text()) == _untimed(rows)
    # Novelty rescored from the imported archive, as from the store's own.
    sign = tmp_path / "novelty_sign.csv"
    subprocess.run(
        [sys.executable, str(HERE / "novelty_sign.py"), str(whole), "--experiment",
         "test", "--csv", str(sign)],
        check=True, env=_env(), cwd=ROOT,
    )  # fmt: skip
    assert (out / "novelty_sign.csv").read_text() == sign.read_text()
    assert any(int(r["learned"]) > 0 for r in csv.DictReader(sign.open()))

    # A seed folder that exists is not run again, even without its store.
    (stores / "seed-1.db").unlink()
    again = subprocess.run(
        ["bash", str(SCRIPT), str(stores), "1", str(out)],
        env=_env(), cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert again.returncode == 0, again.stderr
    assert "seed 1 is in" in again.stderr and "not run again" in again.stderr
    assert not (stores / "seed-1.db").exists()
    assert json.loads((out / "summary.json").read_text()) == json.loads(summary)


def test_the_script_refuses_a_seed_list_it_cannot_read(tmp_path):
    res = subprocess.run(
        ["bash", str(SCRIPT), str(tmp_path / "s"), "1,x", str(tmp_path / "o")],
        env=_env(), cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert res.returncode == 2
    assert "x is not a seed or a range" in res.stderr
    assert not (tmp_path / "s").exists()


def test_the_script_refuses_a_config_file_that_is_not_there(tmp_path):
    res = subprocess.run(
        ["bash", str(SCRIPT), str(tmp_path / "s"), "1", str(tmp_path / "o")],
        env={**_env(), "CONFIG": str(tmp_path / "missing.toml")},
        cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert res.returncode == 2
    assert "CONFIG:" in res.stderr and "missing.toml is not a file" in res.stderr
    assert not (tmp_path / "s").exists()


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_an_ablation_config_reaches_the_seed_store_and_its_export(tmp_path):
    """CONFIG's keys are the experiment's: init and run both read them (run refuses a config
    that is not the named experiment's, so a CONFIG dropped from either call would fail)."""
    config = tmp_path / "ablation.toml"
    config.write_text('[learning]\nfirst_candidate = "mean"\n')
    out, stores = tmp_path / "out", tmp_path / "stores"
    env = {**_env(), "PRESET": "test-code", "EXPERIMENT": "ablation", "CONFIG": str(config)}
    res = subprocess.run(
        ["bash", str(SCRIPT), str(stores), "1", str(out)],
        env=env, cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    with (out / "seeds" / "seed-1" / "ablation" / "experiment.csv").open() as f:
        (row,) = list(csv.DictReader(f))
    learning = json.loads(row["config"])["learning"]
    assert learning["first_candidate"] == "mean"  # the ablation's rule
    assert learning["popsize_rule"] == "log"  # the preset's other code rules kept


def test_an_ablation_needs_an_experiment_name_of_its_own(tmp_path):
    config = tmp_path / "ablation.toml"
    config.write_text("[learning]\n")
    res = subprocess.run(
        ["bash", str(SCRIPT), str(tmp_path / "s"), "1", str(tmp_path / "o")],
        env={**_env(), "CONFIG": str(config)}, cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert res.returncode == 2
    assert "give the campaign an EXPERIMENT name" in res.stderr
    assert not (tmp_path / "s").exists()


def test_a_seed_folder_of_another_experiment_is_not_offered_for_removal(tmp_path):
    out = tmp_path / "o"
    (out / "seeds" / "seed-1" / "replication-code").mkdir(parents=True)
    (out / "seeds" / "seed-1" / "replication-code" / "run.csv").write_text("id\n")
    res = subprocess.run(
        ["bash", str(SCRIPT), str(tmp_path / "s"), "1", str(out)],
        env={**_env(), "EXPERIMENT": "ablation"}, cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert res.returncode == 1
    assert "holds another experiment's export (replication-code), not ablation's" in res.stderr
    assert "remove it" not in res.stderr
    assert (out / "seeds" / "seed-1" / "replication-code" / "run.csv").exists()
