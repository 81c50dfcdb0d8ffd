"""Named starting points for a config: ``paper``, ``demo``, ``replication``, ``test`` (SPEC §10).

A preset is a set of overrides of the specification's defaults. These presets change only
counts — generations, mu, lambda, learning budget, CMA-ES population, episode lengths — never
the algorithm, so a demo or test run exercises exactly the code of a paper-scale run. Two more
select the rules of the authors' code (:mod:`lamarckctl.regime`): ``code`` at the paper's counts
and ``replication-code`` at the replication study's.
"""

from __future__ import annotations

import copy
from typing import Any

from lamarckctl.config import merge
from lamarckctl.errors import ConfigError
from lamarckctl.regime import code_overrides

__all__ = ["PRESETS", "preset_mapping", "PRESET_HELP"]

PRESETS: dict[str, dict[str, Any]] = {
    # The paper's scale: every key at the specification's default.
    "paper": {},
    # A real but small experiment: all four conditions of two seeds in under 4 minutes on 2
    # cores. 3.5 s episodes and 4 CMA-ES generations per lifetime: long enough for learned gaits
    # to move the core forward, so fitness rises from generation 0 to the last
    # (docs/config.md). It keeps the covariances that were or may be inherited (`parents`,
    # which never changes results), so the store stays under 50 MB (docs/store.md).
    "demo": {
        "body": {"init_per_depth": 2},
        "evolution": {"mu": 6, "lambda": 6, "n_mutation": 5, "n_crossover": 1, "generations": 3},
        "learning": {"budget": 32, "popsize": 8},
        "episode": {"settle_steps": 250, "active_steps": 1750},
        "store": {"covariance": "parents"},
    },
    # The replication study (docs/replication.md): the paper's algorithm and CMA-ES population
    # at a scale whose 20 runs (4 conditions × 5 seeds) take about 2 hours on 2 cores. Chosen
    # by the pilot study: with 20 CMA-ES generations of 20 per lifetime, the final mean (what a
    # Lamarckian child inherits) scores close to the best controller; with fewer it scores
    # below 0 in most lifetimes, so Lamarckian children would inherit noise.
    "replication": {
        "body": {"init_per_depth": 3},
        "evolution": {
            "mu": 9,
            "lambda": 9,
            "n_mutation": 7,
            "n_crossover": 2,
            "generations": 5,
        },
        "learning": {"budget": 400, "popsize": 20},
        "episode": {"settle_steps": 1000, "active_steps": 2500},
        "store": {"covariance": "parents"},
    },
    # Seconds: for tests and trying the commands out.
    "test": {
        "body": {"init_per_depth": 2},
        "evolution": {"mu": 6, "lambda": 6, "n_mutation": 5, "n_crossover": 1, "generations": 2},
        "learning": {"budget": 8, "popsize": 4},
        "episode": {"settle_steps": 50, "active_steps": 300},
    },
}
# The authors' code (SPEC §12.1): every rule of lamarckctl.regime at the paper's counts, and
# at the replication study's counts (its settle length stays the replication's, a count).
PRESETS["code"] = code_overrides()
PRESETS["replication-code"] = merge(PRESETS["replication"], code_overrides(keep_counts=True))
PRESETS["test-code"] = merge(PRESETS["test"], code_overrides(keep_counts=True))

#: One line per preset, for help texts and docs.
PRESET_HELP: dict[str, str] = {
    "paper": "the paper's scale (mu = lambda = 30, 50 generations, 1000 episodes of 17 500 steps)",
    "demo": "a small real experiment: minutes on 2 cores",
    "replication": "the replication study: 4 conditions × 5 seeds in about 2 hours on 2 cores",
    "test": "seconds: tiny populations, budgets and episodes",
    "code": "the authors' code's rules (SPEC §12.1) at the paper's scale",
    "replication-code": "the authors' code's rules at the replication study's counts",
    "test-code": "the authors' code's rules at the test preset's counts (seconds)",
}


def preset_mapping(name: str) -> dict[str, Any]:
    """The overrides of preset ``name`` (a fresh copy); raises :class:`ConfigError`."""
    try:
        return copy.deepcopy(PRESETS[name])
    except KeyError:
        raise ConfigError(f"preset {name!r} is unknown; use one of {', '.join(PRESETS)}") from None
