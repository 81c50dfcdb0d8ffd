"""The CMA-ES search distribution as a frozen value (SPEC §5–6).

A :class:`CmaState` is everything needed to continue a CMA-ES run or to hand a learned
distribution to an offspring: mean, step size, covariance, evolution paths, generation counter
and the state of its random generator. Arrays only, no pickles.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["CmaState", "default_state"]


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
    """

    mean: np.ndarray
    sigma: float
    cov: np.ndarray
    p_sigma: np.ndarray
    p_c: np.ndarray
    generation: int = 0
    rng_state: dict[str, Any] | None = None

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
