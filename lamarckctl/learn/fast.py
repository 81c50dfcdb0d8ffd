"""The default CMA-ES engine: the update equations of ``cmaes.CMA`` with O(n^2) work per sample.

``cmaes.CMA`` samples one candidate at a time through ``B @ diag(D)`` (a fresh n x n product per
sample) and builds the rank-mu update from popsize outer products stacked into a
(popsize, n, n) array. At n = 2172 that is over 10 s per generation. :class:`FastEngine` keeps
the same equations (Hansen's tutorial, arXiv:1604.00772, eqs. 41-56, with the library's
constants, active weights and its h_sigma test) and reorganises the arithmetic:

- sampling: ``Y = (Z * D) @ B.T`` for the whole (popsize, n) block of draws Z;
- ``C^{-1/2} y = B ((B^T y) / D)`` from the cached B, D, never forming C^{-1/2};
- ``||C^{-1/2} y_k||`` (for the negative weights) is the norm of ``(B^T y_k) / D``;
- rank-one + rank-mu: ``A+^T A+ - A-^T A-`` with rows ``sqrt(c_mu w_k) y_k`` and
  ``sqrt(c1) p_c``: symmetric products, so C stays exactly symmetric;
- while B = I and D = 1 (from a start with C = I until the first real decomposition), sampling
  and C^{-1/2} skip their matrix products.

The eigendecomposition ``C = B diag(D^2) B^T`` is refreshed every generation
(``eig_mode="every"``, as ``cmaes``) or every :func:`~lamarckctl.learn.params.eigen_interval`
generations (``"lazy"``, the default). Between refreshes the old B, D are used both for
sampling and for C^{-1/2} in the p_sigma update, as the tutorial prescribes; C itself is
updated every generation. A C that is exactly the identity is not decomposed (B = I, D = 1).

The engine also keeps the change of C as the outer products it added (a
:class:`~lamarckctl.learn.state.CovUpdate`: the product of the decays, and each candidate's and
each p_c's vector with its decayed weight), so that the store can keep a short lifetime's C in
factored form. That is bookkeeping only: it never enters the arithmetic of C. It stops (and
:meth:`FastEngine.state` reports no update) once it holds more than n / 5 vectors, where a
factored C is no smaller than a compact dense one.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from lamarckctl.learn.base import Engine, rank_best_first
from lamarckctl.learn.params import EPS, StrategyParams, eigen_interval, strategy_params
from lamarckctl.learn.state import CmaState, CovUpdate

__all__ = ["FastEngine", "EigMode", "EIG_MODES"]

EigMode = Literal["lazy", "every"]
EIG_MODES: tuple[str, ...] = ("lazy", "every")

# The library's caps on sigma (the mean cap is only an assertion there).
_SIGMA_MAX = 1e32
# Beyond this many vectors per dimension the factored change of C is no smaller than the
# store's compact dense encoding (about 1.2 bytes per triangle element against 3.4 bytes per
# vector element), so tracking it would only cost memory.
_UPDATE_ROWS_PER_DIM = 0.2


class FastEngine(Engine):
    """CMA-ES with cached eigenvectors and matrix-product updates (maximising).

    Args:
        start: the distribution to start from (not modified).
        popsize: candidates per generation, at least 4.
        rng: source of the standard normal draws, one (popsize, n) block per generation.
        eig_mode: ``"lazy"`` (default) or ``"every"``.

    Raises:
        ValueError: for an inconsistent start state, popsize or eig_mode.
    """

    def __init__(
        self,
        start: CmaState,
        popsize: int,
        rng: np.random.Generator,
        eig_mode: EigMode = "lazy",
    ) -> None:
        super().__init__(start, popsize, rng)
        if eig_mode not in EIG_MODES:
            raise ValueError(f"eig_mode must be one of {EIG_MODES}, got {eig_mode!r}")
        self._p: StrategyParams = strategy_params(self._n, self._popsize)
        self._eig_mode = eig_mode
        self._interval = 1 if eig_mode == "every" else eigen_interval(self._p)
        self._mean = np.array(start.mean, dtype=float, copy=True)
        self._sigma = float(start.sigma)
        self._C = np.array(start.cov, dtype=float, copy=True)
        self._p_sigma = np.array(start.p_sigma, dtype=float, copy=True)
        self._p_c = np.array(start.p_c, dtype=float, copy=True)
        self._g = int(start.generation)
        self._B = np.eye(self._n)
        self._D = np.ones(self._n)
        self._identity = True  # B = I and D = 1 exactly: sampling and C^{-1/2} are no-ops
        self._fresh = True  # nothing decomposed yet: B, D do not describe the start C
        self._stale = True
        self._since_eig = 0
        self._n_eig = 0
        # The change of C since the start, as outer products (see the module docstring);
        # None once it grew past the limit.
        self._upd_scale = 1.0
        self._upd_rows: list[np.ndarray] | None = []
        self._upd_weights: list[np.ndarray] = []
        self._upd_limit = max(1, int(_UPDATE_ROWS_PER_DIM * self._n))

    # -- public -------------------------------------------------------------------------------
    @property
    def params(self) -> StrategyParams:
        """The strategy constants in use."""
        return self._p

    @property
    def generation(self) -> int:
        return self._g

    @property
    def eigen_interval(self) -> int:
        """Generations between eigendecompositions (1 in ``every`` mode)."""
        return self._interval

    @property
    def n_decompositions(self) -> int:
        """Eigendecompositions computed so far (an identity C counts as none)."""
        return self._n_eig

    def ask(self, z: np.ndarray | None = None) -> np.ndarray:
        if self._fresh or (self._stale and self._since_eig >= self._interval):
            self._decompose()
        zs = self._draw_z(z)
        if self._identity:
            return self._mean + self._sigma * zs  # B = I, D = 1: y = z
        y = (zs * self._D) @ self._B.T  # ~ N(0, C) per row
        return self._mean + self._sigma * y

    def tell(self, solutions: np.ndarray, fitness: np.ndarray) -> None:
        x, f = self._check_tell(solutions, fitness)
        p = self._p
        order = rank_best_first(f)
        y = (x[order] - self._mean) / self._sigma  # (popsize, n), best first
        self._g += 1

        # Selection and recombination (eq. 41), cm = 1.
        y_w = p.weights[: p.mu] @ y[: p.mu]
        self._mean = self._mean + self._sigma * y_w

        # Step-size control (eqs. 43-44) with C^{-1/2} = B D^{-1} B^T of the cached B, D.
        c_inv_sqrt_yw = y_w if self._identity else self._B @ ((self._B.T @ y_w) / self._D)
        cs = p.c_sigma
        self._p_sigma = (1 - cs) * self._p_sigma + math.sqrt(
            cs * (2 - cs) * p.mu_eff
        ) * c_inv_sqrt_yw
        norm_p_sigma = float(np.linalg.norm(self._p_sigma))
        self._sigma *= math.exp((cs / p.d_sigma) * (norm_p_sigma / p.chi_n - 1))
        self._sigma = min(self._sigma, _SIGMA_MAX)

        # h_sigma (p. 28). The library evaluates it with its generation counter already
        # incremented, i.e. the exponent 2 (g + 1) uses the new g; kept for equality.
        left = norm_p_sigma / math.sqrt(1 - (1 - cs) ** (2 * (self._g + 1)))
        right = (1.4 + 2 / (self._n + 1)) * p.chi_n
        h_sigma = 1.0 if left < right else 0.0

        # Covariance path (eq. 45).
        self._p_c = (1 - p.cc) * self._p_c + h_sigma * math.sqrt(p.cc * (2 - p.cc) * p.mu_eff) * y_w

        # Active weights rescaled by n / ||C^{-1/2} y_k||^2 (eq. 46); B is orthogonal, so the
        # norm is that of the eigen-coordinates (B^T y_k) / D.
        w = p.weights
        neg = w < 0
        w_io = w.copy()
        if np.any(neg):
            eig_coords = y[neg] if self._identity else (y[neg] @ self._B) / self._D
            w_io[neg] = w[neg] * (self._n / (np.sum(eig_coords**2, axis=1) + EPS))

        # Covariance update (eq. 47): decay, rank one, rank mu. The rank-one and rank-mu terms
        # are written as A+^T A+ - A-^T A- (rows sqrt(c) * vector), two symmetric products
        # that BLAS computes as one triangle mirrored: C stays exactly symmetric with no
        # extra pass over the n x n matrix.
        delta_h_sigma = (1 - h_sigma) * p.cc * (2 - p.cc)
        decay = 1 + p.c1 * delta_h_sigma - p.c1 - p.cmu * p.weight_sum
        pos = w_io >= 0
        a_pos = np.vstack(
            [y[pos] * np.sqrt(p.cmu * w_io[pos])[:, None], math.sqrt(p.c1) * self._p_c[None, :]]
        )
        self._C *= decay
        self._C += a_pos.T @ a_pos
        if not pos.all():
            a_neg = y[~pos] * np.sqrt(-p.cmu * w_io[~pos])[:, None]
            self._C -= a_neg.T @ a_neg
        self._track_update(decay, y, p.cmu * w_io, p.c1)

        self._stale = True
        self._since_eig += 1

    def state(self) -> CmaState:
        return CmaState(
            mean=self._mean.copy(),
            sigma=float(self._sigma),
            cov=self._C.copy(),
            p_sigma=self._p_sigma.copy(),
            p_c=self._p_c.copy(),
            generation=self._g,
            rng_state=self._rng_state(),
            cov_update=self.cov_update(),
        )

    def cov_update(self) -> CovUpdate | None:
        """The change of C since the start as outer products, or None once it grew too large.

        ``C == scale * C_start + vectors.T @ diag(weights) @ vectors`` up to rounding.
        """
        if self._upd_rows is None:
            return None
        n = self._n
        rows = np.vstack(self._upd_rows) if self._upd_rows else np.zeros((0, n))
        weights = np.concatenate(self._upd_weights) if self._upd_weights else np.zeros(0)
        return CovUpdate(scale=float(self._upd_scale), vectors=rows, weights=weights)

    # -- internals ----------------------------------------------------------------------------
    def _track_update(self, decay: float, y: np.ndarray, w_y: np.ndarray, c1: float) -> None:
        """Record one generation's terms: C <- decay C + sum_k w_y[k] y_k y_k^T + c1 p_c p_c^T."""
        if self._upd_rows is None:
            return
        if sum(r.shape[0] for r in self._upd_rows) + y.shape[0] + 1 > self._upd_limit:
            self._upd_rows, self._upd_weights = None, []
            return
        self._upd_scale *= decay
        for w in self._upd_weights:
            w *= decay
        self._upd_rows.append(np.vstack([y, self._p_c[None, :]]))
        self._upd_weights.append(np.append(w_y, c1))

    def _decompose(self) -> None:
        n = self._n
        if np.array_equal(self._C, np.eye(n)):
            self._B = np.eye(n)
            self._D = np.ones(n)
            self._identity = True
        else:
            # As the library: symmetrise, floor negative eigenvalues, and rebuild C from the
            # decomposition so that C and (B, D) describe the same matrix.
            c = (self._C + self._C.T) / 2
            d2, b = np.linalg.eigh(c)
            d = np.sqrt(np.where(d2 < 0, EPS, d2))
            bd = b * d
            self._C = bd @ bd.T  # B D^2 B^T, exactly symmetric (one triangle, mirrored)
            self._B, self._D = b, d
            self._identity = False
            self._n_eig += 1
        self._fresh = False
        self._stale = False
        self._since_eig = 0
