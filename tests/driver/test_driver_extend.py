"""Extending a finished run: nothing before the extension changes, and the extended run is the
run that was planned longer from the start, bit for bit."""

from __future__ import annotations

import shutil

import pytest
from drivertools import TINY, drive, make_store, snapshot
from storedump import dump

from lamarckctl.errors import ConfigError
from lamarckctl.store.api import Store

#: The reference runs have TINY's 2 generations; extended by 2 more.
G, K = 2, 2


@pytest.fixture(scope="module")
def extended(reference_store, tmp_path_factory):
    """The reference runs (G generations, done) extended to G + K and driven on."""
    path = tmp_path_factory.mktemp("extended") / "extended.db"
    shutil.copy(reference_store, path)
    with Store.open(path) as st:
        for run in st.list_runs():
            st.extend_run(run.id, G + K, experiment_generations=G)
    outcomes = drive(path)
    assert [o.status for o in outcomes] == ["done", "done"]
    return path


@pytest.fixture(scope="module")
def planned_longer(tmp_path_factory):
    """The same runs made with G + K generations from the start."""
    path = tmp_path_factory.mktemp("longer") / "longer.db"
    make_store(path, overrides={"evolution": {**TINY["evolution"], "generations": G + K}})
    outcomes = drive(path)
    assert [o.status for o in outcomes] == ["done", "done"]
    return path


def _first(snap: dict, generations: int) -> dict:
    """The part of a snapshot that generations 0..``generations`` made."""
    out = {}
    for key, data in snap.items():
        keep = {k: v for k, v in data["individuals"].items() if k[0] <= generations}
        out[key] = {
            "individuals": keep,
            "parents": {k: v for k, v in data["parents"].items() if k in keep},
            "cma": {k: v for k, v in data["cma"].items() if k in keep},
            "curves": {k: v for k, v in data["curves"].items() if k in keep},
            "populations": data["populations"][: generations + 1],
            "archive": [e for e in data["archive"] if e[1] <= generations],
        }
    return out


def test_the_first_generations_of_an_extended_run_are_those_of_the_shorter_run(reference, extended):
    after = snapshot(extended)
    assert {k: (d["status"], d["generation"]) for k, d in after.items()} == {
        k: ("done", G + K) for k in reference
    }
    assert _first(after, G) == _first(reference, G)
    # ... and it really went on: K more generations of offspring
    for data in after.values():
        assert max(k[0] for k in data["individuals"]) == G + K


def test_an_extended_run_is_the_run_planned_longer_from_the_start(extended, planned_longer):
    assert snapshot(extended) == snapshot(planned_longer)
    # Bit for bit, every table but the experiment's config (G vs G + K generations).
    a, b = dump(extended), dump(planned_longer)
    assert a.keys() == b.keys()
    assert {t: rows for t, rows in a.items() if t != "experiment"} == {
        t: rows for t, rows in b.items() if t != "experiment"
    }


def test_the_runs_say_they_were_extended(extended):
    with Store.open(extended) as st:  # the refusal below writes nothing
        assert [(r.generations, r.planned_generations(G)) for r in st.list_runs()] == [
            (G + K, G + K)
        ] * 2
        with pytest.raises(ConfigError, match=f"planned for {G + K} generations"):
            st.extend_run(1, G + K, experiment_generations=G)
