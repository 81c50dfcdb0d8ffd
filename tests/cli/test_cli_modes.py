"""The inheritance modes beyond the paper on the command line: naming them, and end to end."""

from __future__ import annotations

import json

import pytest

from lamarckctl.body import Body
from lamarckctl.cli.main import app
from lamarckctl.conditions import (
    ALL_CONDITIONS,
    CONDITIONS,
    MODE_INHERITANCES,
    Condition,
    parse_conditions,
)
from lamarckctl.errors import ConfigError
from lamarckctl.evolve import mapped_vector
from lamarckctl.store.api import Store


class _NoWorkers:
    """Stands in for the worker pool: the driver below submits nothing to it."""

    def close(self, cancel: bool = False) -> None:
        pass


@pytest.fixture
def no_driving(monkeypatch):
    """A driver that drives nothing: these tests check what run decides, not evolution."""
    calls: list[list[int]] = []

    class _Driver:
        def __init__(self, *args: object, **kwargs: object) -> None:
            pass

        def run(self, run_ids: list[int]) -> list[object]:
            calls.append(list(run_ids))
            return []

    monkeypatch.setattr("lamarckctl.driver.Driver", _Driver)
    monkeypatch.setattr("lamarckctl.workers.make_workers", lambda *a, **k: _NoWorkers())
    return calls


def test_sets_of_conditions_name_the_paper_the_modes_and_every_one() -> None:
    assert parse_conditions(["all"]) == list(CONDITIONS)
    modes = parse_conditions(["modes"])
    assert [c.inheritance for c in modes] == [i for i in MODE_INHERITANCES for _ in range(2)]
    assert parse_conditions(["every"]) == list(ALL_CONDITIONS)
    assert parse_conditions(["modes,novelty"]) == [Condition(i, True) for i in MODE_INHERITANCES]
    assert parse_conditions(["all,no-novelty"]) == [
        Condition("darwin", False),
        Condition("lamarck", False),
    ]
    # In the order given, each once.
    assert parse_conditions(["lamarck-gated,novelty", "all,novelty", "lamarck,novelty"]) == [
        Condition("lamarck-gated", True),
        Condition("darwin", True),
        Condition("lamarck", True),
    ]
    with pytest.raises(ConfigError, match="'modes,sometimes' is not a set of conditions"):
        parse_conditions(["modes,sometimes"])
    with pytest.raises(ConfigError, match="'lamarck-gated' is not a condition"):
        parse_conditions(["lamarck-gated"])


def test_run_plans_the_runs_of_a_set_of_modes(runner, tmp_path, no_driving) -> None:
    db = tmp_path / "s.db"
    res = runner.invoke(
        app,
        ["--db", str(db), "run", "--conditions", "modes,novelty", "--conditions",
         "lamarck-mean,no-novelty", "--seeds", "1-2", "--preset", "test"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    with Store.open(db, readonly=True) as st:
        runs = [(r.inheritance.value, r.novelty, r.seed) for r in st.list_runs()]
        ids = [r.id for r in st.list_runs()]
    want = [(i, True, s) for i in MODE_INHERITANCES for s in (1, 2)]
    assert runs == want + [("lamarck-mean", False, 1), ("lamarck-mean", False, 2)]
    assert no_driving == [ids]  # all of them handed to one driver


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--inheritance", "lamarck-medium"], "error: --inheritance: must be darwin or lamarck, "),
        (["--conditions", "modes,sometimes"], "error: --conditions 'modes,sometimes' is not a set"),
        (["--conditions", "lamarck-best"], "error: --conditions 'lamarck-best' is not a condition"),
    ],
)
def test_bad_modes_are_one_line_exit_2_and_create_no_store(runner, tmp_path, args, message):
    db = tmp_path / "none.db"
    res = runner.invoke(app, ["--db", str(db), "run", *args])
    assert res.exit_code == 2, res.output
    assert res.stderr.startswith(message)
    assert len(res.stderr.strip().splitlines()) == 1
    assert not db.exists()


def test_bad_config_keys_of_the_modes_name_the_key(runner, tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[inheritance]\nscale = 0.0\n")
    res = runner.invoke(app, ["--db", str(tmp_path / "s.db"), "init", "--config", str(bad)])
    assert res.exit_code == 2
    assert res.stderr.strip() == "error: config: inheritance.scale: must be > 0.0, got 0.0"
    bad.write_text("[inheritance]\nthreshold = -1.0\n")
    res = runner.invoke(app, ["--db", str(tmp_path / "s.db"), "init", "--config", str(bad)])
    assert res.stderr.strip() == "error: config: inheritance.threshold: must be >= 0.0, got -1.0"


def _ok(res) -> None:
    assert res.exit_code == 0, res.output


def test_a_mode_end_to_end_at_the_test_preset(runner, tmp_path) -> None:
    db = tmp_path / "modes.db"
    base = ["--db", str(db)]
    _ok(runner.invoke(app, [*base, "init", "--preset", "test"]))
    for inh in ("lamarck-best", "lamarck"):
        res = runner.invoke(
            app, [*base, "run", "--inheritance", inh, "--novelty", "--seeds", "1",
                  "--backend", "inline", "--preset", "test"],
        )  # fmt: skip
        _ok(res)
    with Store.open(db, readonly=True) as st:
        best_run, lamarck_run = st.list_runs()
        assert (best_run.inheritance.value, best_run.status.value) == ("lamarck-best", "done")
        # Each offspring of a learned donor starts from the donor's best parameters, mapped.
        carried = 0
        for ind in st.individuals(best_run.id):
            if ind.generation == 0 or ind.status.value != "ok":
                continue
            donor = st.get_individual(st.donor(ind.id))
            start = st.get_cma_state(ind.id, "start")
            if donor.status.value != "ok":
                assert not start.mean.any()
                continue
            want = mapped_vector(
                Body.from_json(ind.genotype), Body.from_json(donor.genotype),
                st.best_params(donor.id),
            )  # fmt: skip
            assert start.mean.tobytes() == want.tobytes()
            carried += 1
        assert carried > 0
        # Same seed, same initial population: the two runs are a pair.
        g0 = [[i.genotype for i in st.individuals(r.id, generation=0)] for r in st.list_runs()]
        assert g0[0] == g0[1]
    res = runner.invoke(app, [*base, "stats", "paired", "--json"])
    _ok(res)
    doc = json.loads(res.stdout)
    mine = [t for t in doc["tests"] if t["a"] == "lamarck-best,novelty"]
    assert [(t["test"], t["b"], t["n_a"]) for t in mine] == [
        ("paired-t", "lamarck,novelty", 1),
        ("wilcoxon", "lamarck,novelty", 1),
    ]
    res = runner.invoke(
        app, [*base, "stats", "welch", "--a", "lamarck-best,novelty", "--b", "lamarck,novelty",
              "--json"],
    )  # fmt: skip
    _ok(res)
    assert json.loads(res.stdout)["tests"][0]["n_a"] == 1
    _ok(runner.invoke(app, [*base, "stats", "summary"]))
    _ok(runner.invoke(app, [*base, "stats", "mannwhitney"]))
    _ok(runner.invoke(app, [*base, "stats", "capped", "--inheritance", "lamarck-best"]))
    figs = tmp_path / "figs"
    res = runner.invoke(
        app, [*base, "plot", "all", "-o", str(figs), "--conditions", "lamarck-best,novelty",
              "--conditions", "lamarck,novelty", "--dpi", "40"],
    )  # fmt: skip
    _ok(res)
    assert sorted(p.name for p in figs.iterdir()) == [
        "capped.png", "difference.png", "fitness.png", "initial.png", "similarity.png",
    ]  # fmt: skip
    out = tmp_path / "report"
    _ok(runner.invoke(app, [*base, "report", "-o", str(out), "--dpi", "40"]))
    html = (out / "index.html").read_text()
    assert "<td>lamarck-best,novelty</td>" in html
    assert "Inheritance modes beyond the paper" in html
    res = runner.invoke(app, [*base, "inspect", "runs", "--json"])
    _ok(res)
    assert "lamarck-best,novelty" in res.stdout
    exported = tmp_path / "export"
    _ok(runner.invoke(app, [*base, "export", "-o", str(exported)]))
    (folder,) = exported.iterdir()  # the experiment's own folder
    runs_csv = folder / "run.csv"
    assert "lamarck-best" in runs_csv.read_text()
    # A bad --conditions is refused before anything is drawn.
    res = runner.invoke(app, [*base, "plot", "fitness", "-o", str(figs), "--conditions", "x"])
    assert res.exit_code == 2 and "--conditions 'x' is not a condition" in res.stderr
