"""The CMA-ES search distribution as a frozen value (SPEC §5–6).

A :class:`CmaState` is everything needed to continue a CMA-ES run or to hand a learned
distribution to an offspring: mean, step size, covariance, evolution paths, generation counter
and the state of its random generator. Arrays only, no pickles.

A state that an engine exports after a lifetime may also say how its covariance came about: a
:class:`CovUpdate` (``C = scale * C_start + V^T diag(w) V``, every rank-one and rank-mu term of
the lifetime). The store uses it to keep a short lifetime's C in factored form.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["CmaState", "CovUpdate", "default_state"]


@dataclass(frozen=True, eq=False)
class CovUpdate:
    """How a lifetime changed C: ``C = scale * C_start + vectors.T @ diag(weights) @ vectors``.

    CMA-ES updates C by decaying it and adding weighted outer products (Hansen's tutorial,
    eq. 47): one per candidate (rank-mu, weights negative for the worst half in active CMA) and
    one of the evolution path p_c (rank-one). Over G generations that is ``scale`` = the product
    of the decays, and (popsize + 1) G vectors whose weights have been decayed since they were
    added. The identity holds up to floating-point rounding (the engine sums the terms
    generation by generation, and rebuilds C from its eigendecomposition from time to time).

    Attributes:
        scale: the factor on the start covariance.
        vectors: (r, n), one added direction per row.
        weights: (r,), the weight of each row's outer product.
    """

    scale: float
    vectors: np.ndarray
    weights: np.ndarray

    @property
    def rank(self) -> int:
        """The number of outer products (an upper bound on the rank of the change)."""
        return int(self.weights.shape[0])


@dataclass(frozen=True, eq=False)
class CmaState:
    """A CMA-ES distribution and the bookkeeping to continue from it.

    Attributes:
        mean: distribution mean (n,).
        sigma: global step size.
        cov: covariance matrix C (n, n), symmetric positive definite.
        p_sigma: evolution path for sigma (n,); zeros at a fresh start.
        p_c: evolution path for C (n,); zeros at a fresh start.
        generation: CMA generations done so far.
        rng_state: ``numpy.random.Generator.bit_generator.state`` (a JSON-able dict), or None.
        cov_update: how ``cov`` follows from the covariance the engine started from, when the
            engine tracked it (the ``fast`` engine does, for short lifetimes); else None. Not
            part of :meth:`equals`.
    """

    mean: np.ndarray
    sigma: float
    cov: np.ndarray
    p_sigma: np.ndarray
    p_c: np.ndarray
    generation: int = 0
    rng_state: dict[str, Any] | None = None
    cov_update: CovUpdate | None = None

    @property
    def dim(self) -> int:
        return int(self.mean.shape[0])

    def equals(self, other: CmaState, atol: float = 0.0) -> bool:
        """Element-wise equality (exact by default) of every field."""
        return (
            self.dim == other.dim
            and self.generation == other.generation
            and abs(self.sigma - other.sigma) <= atol
            and bool(np.allclose(self.mean, other.mean, atol=atol, rtol=0))
            and bool(np.allclose(self.cov, other.cov, atol=atol, rtol=0))
            and bool(np.allclose(self.p_sigma, other.p_sigma, atol=atol, rtol=0))
            and bool(np.allclose(self.p_c, other.p_c, atol=atol, rtol=0))
        )


def default_state(dim: int, sigma0: float = 0.5, mean: np.ndarray | None = None) -> CmaState:
    """The Darwinian start: mean 0 (or ``mean``), sigma0, C = I, zero paths (SPEC §5)."""
    m = np.zeros(dim) if mean is None else np.asarray(mean, dtype=float).copy()
    if m.shape != (dim,):
        raise ValueError(f"mean has shape {m.shape}, expected ({dim},)")
    return CmaState(
        mean=m,
        sigma=float(sigma0),
        cov=np.eye(dim),
        p_sigma=np.zeros(dim),
        p_c=np.zeros(dim),
    )
