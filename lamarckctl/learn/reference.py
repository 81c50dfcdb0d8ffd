"""The reference engine: ``cmaes.CMA`` as is, behind the :class:`~lamarckctl.learn.base.Engine` API.

Three things connect the library to lamarckctl's conventions:

- *Maximising.* ``cmaes`` minimises; it is told ``-f`` (NaN as +inf, see
  :func:`~lamarckctl.learn.base.minimisation_values`).
- *Starting from any state.* The constructor only accepts a mean, sigma and covariance; the
  evolution paths and the generation counter (which enters the h_sigma test) are set on the
  private attributes ``_p_sigma``, ``_pc`` and ``_g`` of ``cmaes`` 0.13, and read back from
  ``_mean``, ``_sigma``, ``_C`` for :meth:`CmaesEngine.state`. The pinned dependency range
  (``cmaes>=0.13,<0.14``) guards these names; a test round-trips a non-trivial state.
- *Randomness.* The library draws ``randn(n)`` per candidate from its own ``RandomState``. That
  object is replaced by a feeder that hands out the rows of one (popsize, n) block per
  generation, drawn from lamarckctl's generator exactly as :class:`FastEngine` draws it. So both
  engines see the same numbers from the same seed, and the generator's state can be saved.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from lamarckctl.learn.base import Engine, minimisation_values
from lamarckctl.learn.state import CmaState

if TYPE_CHECKING:
    from cmaes import CMA

__all__ = ["CmaesEngine"]


class _RowFeeder:
    """Stands in for ``cmaes``' ``RandomState``: ``randn(n)`` returns the next queued row."""

    def __init__(self) -> None:
        self._rows: np.ndarray = np.empty((0, 0))
        self._next = 0

    def load(self, rows: np.ndarray) -> None:
        self._rows = rows
        self._next = 0

    @property
    def remaining(self) -> int:
        return int(self._rows.shape[0]) - self._next

    def randn(self, *shape: int) -> np.ndarray:
        if self.remaining <= 0 or shape != (self._rows.shape[1],):
            raise RuntimeError("cmaes drew more normals than one generation provides")
        row = self._rows[self._next].copy()
        self._next += 1
        return row


class CmaesEngine(Engine):
    """``cmaes.CMA`` (no bounds, default constants, eigendecomposition every generation).

    Args:
        start: the distribution to start from (not modified).
        popsize: candidates per generation, at least 4.
        rng: source of the standard normal draws, one (popsize, n) block per generation.
    """

    def __init__(self, start: CmaState, popsize: int, rng: np.random.Generator) -> None:
        # cmaes imports scipy (a second or more): only a run on this engine pays for it.
        from cmaes import CMA

        super().__init__(start, popsize, rng)
        opt = CMA(
            mean=np.array(start.mean, dtype=float, copy=True),
            sigma=float(start.sigma),
            population_size=self._popsize,
            cov=np.array(start.cov, dtype=float, copy=True),
        )
        # Continue from the given paths and generation (see the module docstring).
        opt._p_sigma = np.array(start.p_sigma, dtype=float, copy=True)
        opt._pc = np.array(start.p_c, dtype=float, copy=True)
        opt._g = int(start.generation)
        self._feeder = _RowFeeder()
        opt._rng = self._feeder
        self._opt = opt

    @property
    def optimizer(self) -> CMA:
        """The wrapped ``cmaes.CMA`` object (for inspection in tests)."""
        return self._opt

    @property
    def generation(self) -> int:
        return int(self._opt.generation)

    def ask(self, z: np.ndarray | None = None) -> np.ndarray:
        self._feeder.load(self._draw_z(z))
        x = np.stack([self._opt.ask() for _ in range(self._popsize)])
        assert self._feeder.remaining == 0
        return x

    def tell(self, solutions: np.ndarray, fitness: np.ndarray) -> None:
        x, f = self._check_tell(solutions, fitness)
        values = minimisation_values(f)
        self._opt.tell([(x[k].copy(), float(values[k])) for k in range(self._popsize)])

    def state(self) -> CmaState:
        opt = self._opt
        return CmaState(
            mean=np.array(opt._mean, dtype=float, copy=True),
            sigma=float(opt._sigma),
            cov=np.array(opt._C, dtype=float, copy=True),
            p_sigma=np.array(opt._p_sigma, dtype=float, copy=True),
            p_c=np.array(opt._pc, dtype=float, copy=True),
            generation=int(opt._g),
            rng_state=self._rng_state(),
        )
