"""Tiny runs under the authors' code's rules: their config and a store of them (regime tests)."""

from __future__ import annotations

from pathlib import Path

from lamarckctl.config import ExperimentConfig, config_from_mapping, merge
from lamarckctl.driver import Driver
from lamarckctl.regime import code_overrides
from lamarckctl.store.api import Store
from lamarckctl.workers import InlineWorkers

#: 4 + 3 × 4 individuals per run; a budget of 30 is 2 CMA-ES generations of 26-27 (log rule).
TINY = {
    "body": {"init_depths": [3, 4], "init_per_depth": 2},
    "evolution": {"mu": 4, "lambda": 4, "n_mutation": 3, "n_crossover": 1, "generations": 3},
    "learning": {"budget": 30, "popsize": 4},
    "episode": {"settle_steps": 20, "active_steps": 100},
}
CONDITIONS = (("darwin", True, 3), ("lamarck", True, 3))


def code_config() -> ExperimentConfig:
    return config_from_mapping(merge(TINY, code_overrides(keep_counts=True)), "test")


def make_code_store(path: Path) -> Path:
    """A store with the tiny code-regime runs of :data:`CONDITIONS`, driven inline."""
    with Store.open(path, create=True) as st:
        exp = st.create_experiment("code", code_config().to_dict())
        ids = [st.create_run(exp.id, inh, nov, seed).id for inh, nov, seed in CONDITIONS]
        with InlineWorkers() as pool:
            outcomes = Driver(st, pool).run(ids)
    assert [o.status for o in outcomes] == ["done", "done"]
    return path
