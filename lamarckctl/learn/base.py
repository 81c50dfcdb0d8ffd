"""The ask/tell interface every CMA-ES engine implements, and the ranking rule they share.

An :class:`Engine` is built from a :class:`~lamarckctl.learn.state.CmaState`, a population size
and a random generator. ``ask`` returns one generation of candidates, ``tell`` takes them back
with their fitness (maximised) and updates the distribution, ``state`` exports it. Engines never
evaluate anything themselves.

Failed candidates: a fitness of NaN ranks below every number (as if it were -inf); candidates
of equal rank keep their sampling order. Both engines use this rule, so they rank a generation
identically.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from lamarckctl.learn.params import MIN_POPSIZE
from lamarckctl.learn.state import CmaState

__all__ = ["Engine", "minimisation_values", "rank_best_first"]


def minimisation_values(fitness: np.ndarray) -> np.ndarray:
    """Fitness (maximised, NaN = failed) as values to minimise: ``-f``, NaN mapped to +inf."""
    f = np.asarray(fitness, dtype=float)
    return np.where(np.isnan(f), np.inf, -f)


def rank_best_first(fitness: np.ndarray) -> np.ndarray:
    """Indices that order ``fitness`` best first; NaN last; ties keep their original order.

    A stable sort of :func:`minimisation_values`, which is exactly the order ``cmaes.CMA.tell``
    produces with Python's stable ``list.sort`` on the same values.
    """
    return np.argsort(minimisation_values(fitness), kind="stable")


def _check_state(start: CmaState) -> None:
    n = start.dim
    if n < 1:
        raise ValueError("CMA state has an empty mean; a body needs at least one parameter")
    if start.cov.shape != (n, n):
        raise ValueError(f"CMA state cov has shape {start.cov.shape}, expected ({n}, {n})")
    if start.p_sigma.shape != (n,) or start.p_c.shape != (n,):
        raise ValueError(
            f"CMA state paths have shapes {start.p_sigma.shape} and {start.p_c.shape}, "
            f"expected ({n},)"
        )
    if not (np.isfinite(start.sigma) and start.sigma > 0):
        raise ValueError(f"CMA state sigma must be a positive number, got {start.sigma!r}")
    if not (np.all(np.isfinite(start.mean)) and np.all(np.isfinite(start.cov))):
        raise ValueError("CMA state mean and cov must be finite")
    if start.generation < 0:
        raise ValueError(f"CMA state generation must be >= 0, got {start.generation}")


class Engine(ABC):
    """One CMA-ES run as an ask/tell object (maximising).

    Args:
        start: the distribution to start from (not modified).
        popsize: candidates per generation (lambda), at least 4.
        rng: the only source of randomness; its state is exported by :meth:`state`.

    Raises:
        ValueError: for an inconsistent start state or a popsize below 4.
    """

    def __init__(self, start: CmaState, popsize: int, rng: np.random.Generator) -> None:
        _check_state(start)
        if popsize < MIN_POPSIZE:
            raise ValueError(f"popsize must be at least {MIN_POPSIZE}, got {popsize}")
        self._popsize = int(popsize)
        self._n = start.dim
        self._rng = rng

    @property
    def popsize(self) -> int:
        """Candidates per generation."""
        return self._popsize

    @property
    def dim(self) -> int:
        """Dimension of the search space (the controller's parameter count)."""
        return self._n

    @abstractmethod
    def ask(self, z: np.ndarray | None = None) -> np.ndarray:
        """One generation of candidates, (popsize, n).

        Args:
            z: standard normal draws (popsize, n) to use instead of drawing from the generator;
                for validation against another implementation fed the same numbers.
        """

    @abstractmethod
    def tell(self, solutions: np.ndarray, fitness: np.ndarray) -> None:
        """Update the distribution from the candidates of the last :meth:`ask`.

        Args:
            solutions: the candidates (popsize, n), in any order.
            fitness: their fitness (popsize,), maximised; NaN marks a failed candidate.
        """

    @abstractmethod
    def state(self) -> CmaState:
        """The current distribution, with ``rng_state`` set from the generator."""

    @property
    @abstractmethod
    def generation(self) -> int:
        """CMA generations done so far (the start state's count plus the tells since)."""

    # -- helpers for subclasses -------------------------------------------------------------
    def _draw_z(self, z: np.ndarray | None) -> np.ndarray:
        if z is None:
            # One block per generation: row k is candidate k's draw.
            return self._rng.standard_normal((self._popsize, self._n))
        z = np.asarray(z, dtype=float)
        if z.shape != (self._popsize, self._n):
            raise ValueError(f"z has shape {z.shape}, expected ({self._popsize}, {self._n})")
        return z

    def _check_tell(
        self, solutions: np.ndarray, fitness: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(solutions, dtype=float)
        f = np.asarray(fitness, dtype=float)
        if x.shape != (self._popsize, self._n):
            raise ValueError(
                f"solutions have shape {x.shape}, expected ({self._popsize}, {self._n})"
            )
        if f.shape != (self._popsize,):
            raise ValueError(f"fitness has shape {f.shape}, expected ({self._popsize},)")
        return x, f

    def _rng_state(self) -> dict:
        return dict(self._rng.bit_generator.state)
