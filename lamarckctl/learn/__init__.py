"""Lifetime learning: CMA-ES over a controller's parameters (SPEC §5).

A lifetime starts from a :class:`CmaState` (the Darwinian default or an inherited one), evaluates
the start mean once (the initial fitness), then runs CMA-ES generations until the budget is
spent, keeping the best parameters, the final distribution and the learning curve. Two engines
share one ask/tell interface: ``fast`` (default; the update equations of ``cmaes.CMA`` with O(n^2)
work per sample and a lazy eigendecomposition) and ``cmaes`` (the library itself). Pure code: the
fitness function and the random generator come in as arguments.
"""

from lamarckctl.learn.base import Engine, minimisation_values, rank_best_first
from lamarckctl.learn.engines import EIG_MODES, ENGINES, make_engine
from lamarckctl.learn.fast import FastEngine
from lamarckctl.learn.loop import LearningResult, learn, n_generations, start_mean
from lamarckctl.learn.params import StrategyParams, eigen_interval, strategy_params
from lamarckctl.learn.reference import CmaesEngine
from lamarckctl.learn.state import CmaState, default_state

__all__ = [
    "EIG_MODES",
    "ENGINES",
    "CmaState",
    "CmaesEngine",
    "Engine",
    "FastEngine",
    "LearningResult",
    "StrategyParams",
    "default_state",
    "eigen_interval",
    "learn",
    "make_engine",
    "minimisation_values",
    "n_generations",
    "rank_best_first",
    "start_mean",
    "strategy_params",
]
