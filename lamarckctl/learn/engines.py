"""Choosing a CMA-ES engine by name (SPEC §5): ``fast`` (default) or ``cmaes`` (the reference).

Both engines implement :class:`~lamarckctl.learn.base.Engine`, use the same constants and the
same ranking of failed candidates, and draw their normals the same way, so from the same state
and generator they produce the same candidates up to rounding (``every`` mode) — the validation
tests hold them to 1e-10.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from lamarckctl.errors import ConfigError
from lamarckctl.learn.base import Engine, minimisation_values, rank_best_first
from lamarckctl.learn.fast import EIG_MODES, EigMode, FastEngine
from lamarckctl.learn.params import MIN_POPSIZE
from lamarckctl.learn.reference import CmaesEngine
from lamarckctl.learn.state import CmaState

__all__ = [
    "ENGINES",
    "EIG_MODES",
    "CmaesEngine",
    "EigMode",
    "Engine",
    "EngineName",
    "FastEngine",
    "make_engine",
    "minimisation_values",
    "rank_best_first",
]

EngineName = Literal["fast", "cmaes"]
ENGINES: tuple[str, ...] = ("fast", "cmaes")


def make_engine(
    name: str,
    state: CmaState,
    popsize: int,
    rng: np.random.Generator,
    eig_mode: str = "lazy",
) -> Engine:
    """An engine started from ``state``.

    Args:
        name: ``"fast"`` or ``"cmaes"``.
        state: the starting distribution.
        popsize: candidates per generation, at least 4.
        rng: the engine's random generator.
        eig_mode: ``"lazy"`` or ``"every"`` for the fast engine; ``cmaes`` always decomposes
            every generation and accepts either value.

    Raises:
        ConfigError: for an unknown engine name or eig mode, or a popsize below 4.
    """
    if name not in ENGINES:
        raise ConfigError(f"unknown CMA-ES engine {name!r}; use one of {', '.join(ENGINES)}")
    if eig_mode not in EIG_MODES:
        raise ConfigError(
            f"unknown eigendecomposition mode {eig_mode!r}; use one of {', '.join(EIG_MODES)}"
        )
    if popsize < MIN_POPSIZE:
        raise ConfigError(f"CMA-ES popsize must be at least {MIN_POPSIZE}, got {popsize}")
    if name == "cmaes":
        return CmaesEngine(state, popsize, rng)
    mode: EigMode = "every" if eig_mode == "every" else "lazy"
    return FastEngine(state, popsize, rng, eig_mode=mode)
