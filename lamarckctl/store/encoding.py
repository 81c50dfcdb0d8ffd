"""A CMA state as the store writes it: one ``cma_state`` row's values, computed anywhere.

The store's rules for a covariance (:mod:`lamarckctl.store.covariance`) are pure functions of
the state, the covariance the lifetime started from in the factored form the store rebuilds it
in (:class:`FactoredCov`), and the experiment's codec. This module holds them without a
session, so a worker encodes its lifetime's final state itself and the driver only writes the
bytes (:class:`StateRow`); the store applies the very same functions to states it is handed
dense. Nothing here opens a database.

A worker receives the start's factored form as a :class:`PackedChain`: its vectors as float32
(every stored vector was float32, so nothing is lost), and its base, when it is a whole
matrix equal to the start C the task carries anyway, as a reference to that C.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np
from threadpoolctl import threadpool_limits

from lamarckctl.learn.state import CmaState, CovUpdate
from lamarckctl.store.codecs import (
    COMPACT,
    LOWRANK_CODEC,
    VECTOR_DTYPE,
    decode_update,
    encode_cov_measured,
    encode_update,
    encode_vector,
    update_tolerance,
)

__all__ = [
    "FactoredCov",
    "PackedChain",
    "StateRow",
    "MAX_CHAIN_DEPTH",
    "MAX_CHAIN_ROWS_PER_DIM",
    "dense_codec",
    "is_identity",
    "encode_final",
    "inherited_chain",
    "state_row",
]

#: A factored final rebuilt through more Lamarckian generations than this is stored dense.
MAX_CHAIN_DEPTH = 16
#: ... and so is one whose chain holds more vectors than this fraction of the dimension.
MAX_CHAIN_ROWS_PER_DIM = 0.5
# A factored encoding this small (4 bits per triangle element) is kept without also trying the
# dense one: triu-q10-zlib needs about 9 bits per element on a learned C.
_SURELY_SMALLER_BITS = 4


@dataclass(frozen=True, eq=False)
class FactoredCov:
    """``C = base + vectors.T @ diag(weights) @ vectors``; base is a diagonal (n,) or dense (n, n).

    ``depth`` counts the factored levels summed in (0 for a matrix decoded whole).
    """

    base: np.ndarray
    vectors: np.ndarray
    weights: np.ndarray
    depth: int

    @classmethod
    def identity(cls, n: int) -> FactoredCov:
        return cls(np.ones(n), np.zeros((0, n)), np.zeros(0), 0)

    @classmethod
    def whole(cls, cov: np.ndarray) -> FactoredCov:
        return cls(cov, np.zeros((0, cov.shape[0])), np.zeros(0), 0)

    @property
    def rows(self) -> int:
        return int(self.weights.shape[0])

    def then(self, update: CovUpdate) -> FactoredCov:
        """The C a lifetime ends with that started from this one: ``scale * self + V^T W V``."""
        a = update.scale
        return FactoredCov(
            self.base * a,
            np.vstack([self.vectors, update.vectors]),
            np.concatenate([self.weights * a, update.weights]),
            self.depth + 1,
        )

    def mapped(self, idx_child: np.ndarray, idx_donor: np.ndarray, n_child: int) -> FactoredCov:
        """SPEC §6's map onto a child's parameters: the corresponding block, identity elsewhere."""
        base: np.ndarray
        if self.base.ndim == 1:
            base = np.ones(n_child)
            base[idx_child] = self.base[idx_donor]
        else:
            base = np.eye(n_child)
            base[np.ix_(idx_child, idx_child)] = self.base[np.ix_(idx_donor, idx_donor)]
        vectors = np.zeros((self.rows, n_child))
        vectors[:, idx_child] = self.vectors[:, idx_donor]
        return FactoredCov(base, vectors, self.weights, self.depth)

    def dense(self) -> np.ndarray:
        """C as an (n, n) matrix, exactly symmetric (two symmetric products, one thread)."""
        n = self.base.shape[0]
        pos = self.weights >= 0
        with threadpool_limits(limits=1):
            a = self.vectors[pos] * np.sqrt(self.weights[pos])[:, None]
            c = a.T @ a  # a symmetric product: one triangle computed, mirrored exactly
            if not pos.all():
                b = self.vectors[~pos] * np.sqrt(-self.weights[~pos])[:, None]
                c -= b.T @ b
        if self.base.ndim == 1:
            c.flat[:: n + 1] += self.base
        else:
            c += self.base
        return c


@dataclass(frozen=True, eq=False)
class PackedChain:
    """A start's :class:`FactoredCov` for the trip to a worker.

    Attributes:
        base: the diagonal (n,), a dense (n, n) matrix, or None when the base is the start C
            itself (bit for bit) that the task carries.
        vectors: (r, n) float32, exactly the stored vectors.
        weights: (r,) float64.
        depth: factored levels summed in.
    """

    base: np.ndarray | None
    vectors: np.ndarray
    weights: np.ndarray
    depth: int

    @classmethod
    def pack(cls, chain: FactoredCov, start_cov: np.ndarray) -> PackedChain:
        """``chain`` for a task whose start C is ``start_cov``."""
        base: np.ndarray | None = chain.base
        if chain.base.ndim == 2 and _same_bits(chain.base, start_cov):
            base = None
        vectors = chain.vectors.astype(np.float32)
        assert np.array_equal(vectors, chain.vectors), "a chain's vectors are float32 values"
        return cls(base, vectors, chain.weights, chain.depth)

    def unpack(self, start_cov: np.ndarray) -> FactoredCov:
        """The :class:`FactoredCov` this was packed from."""
        base = start_cov if self.base is None else self.base
        return FactoredCov(base, self.vectors.astype(np.float64), self.weights, self.depth)


@dataclass(frozen=True, eq=False)
class StateRow:
    """One ``cma_state`` row's values (the individual's id aside), ready to be written."""

    phase: Literal["start", "final"]
    dim: int
    sigma: float
    generation: int
    dtype: str
    mean: bytes
    p_sigma: bytes
    p_c: bytes
    cov_codec: str
    cov: bytes | None
    cov_bytes: int
    cov_error: float
    rng_state: dict[str, Any] | None

    def values(self) -> dict[str, Any]:
        """The columns as keyword arguments of the ORM row."""
        return asdict(self)

    @property
    def size(self) -> int:
        """Bytes of the arrays it holds (what it costs to carry)."""
        return len(self.mean) + len(self.p_sigma) + len(self.p_c) + self.cov_bytes


def state_row(state: CmaState, phase: str, codec: str, cov: bytes | None, error: float) -> StateRow:
    """The row of ``state`` with its covariance stored as ``cov`` in ``codec``."""
    return StateRow(
        phase="start" if phase == "start" else "final",
        dim=state.dim,
        sigma=float(state.sigma),
        generation=int(state.generation),
        dtype=VECTOR_DTYPE,
        mean=encode_vector(state.mean),
        p_sigma=encode_vector(state.p_sigma),
        p_c=encode_vector(state.p_c),
        cov_codec=codec,
        cov=cov,
        cov_bytes=0 if cov is None else len(cov),
        cov_error=error,
        rng_state=state.rng_state,
    )


def inherited_chain(
    donor_final: FactoredCov, start_cov: np.ndarray, idx_child: np.ndarray, idx_donor: np.ndarray
) -> FactoredCov:
    """The factored form of an inherited start C: the donor's final, mapped (SPEC §6).

    ``start_cov`` is the C the offspring starts from (the donor's final C mapped). A donor's
    final stored whole maps to exactly that C (up to the sign of a zero, which no stored byte
    or error depends on), so it is used as it is rather than copied.
    """
    if donor_final.rows == 0 and donor_final.base.ndim == 2:
        return FactoredCov.whole(start_cov)
    return donor_final.mapped(idx_child, idx_donor, start_cov.shape[0])


def dense_codec(codec: str) -> str:
    """The whole-matrix encoding ``codec`` writes (``compact``'s is ``triu-q10-zlib``)."""
    return "triu-q10-zlib" if codec == COMPACT else codec


def encode_final(state: CmaState, start: FactoredCov | None, codec: str) -> StateRow:
    """The row of a lifetime's final state (``start``: its start C as the store rebuilds it).

    With ``compact``: ``lowrank-f32`` relative to ``start`` when the engine handed over the
    change of C, the chain stays short, the rebuilt C is within
    :func:`~lamarckctl.store.codecs.update_tolerance` and the bytes are fewer than the dense
    ``triu-q10-zlib`` ones; else the dense encoding of ``codec``.
    """
    if codec == COMPACT and state.cov_update is not None and start is not None:
        factored = _try_factored(state, start)
        if factored is not None:
            return factored
    dense = dense_codec(codec)
    data, err = encode_cov_measured(state.cov, dense)
    return state_row(state, "final", dense, data, err)


def _try_factored(state: CmaState, chain: FactoredCov) -> StateRow | None:
    """The ``lowrank-f32`` row of a final state, or None when the dense one is better."""
    assert state.cov_update is not None
    n = state.dim
    update = state.cov_update
    if update.vectors.shape[1:] != (n,) or not np.all(np.isfinite(update.vectors)):
        return None
    if chain.depth + 1 > MAX_CHAIN_DEPTH or chain.rows + update.rank > (MAX_CHAIN_ROWS_PER_DIM * n):
        return None
    data = encode_update(update)
    stored = decode_update(data, n)  # the float32 vectors, as they will be read back
    err = _max_abs_difference(chain.then(stored).dense(), state.cov)
    if not err <= update_tolerance(stored, state.cov):
        return None
    if len(data) * 8 > _SURELY_SMALLER_BITS * n * (n - 1) // 2:
        dense, _ = encode_cov_measured(state.cov, "triu-q10-zlib")
        if len(dense) <= len(data):
            return None
    return state_row(state, "final", LOWRANK_CODEC, data, err)


def _max_abs_difference(mine: np.ndarray, other: np.ndarray) -> float:
    """max |mine - other|, computed in ``mine``'s memory (it is consumed)."""
    np.subtract(mine, other, out=mine)
    np.abs(mine, out=mine)
    return float(mine.max(initial=0.0))


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Bit for bit (0.0 and -0.0 differ), without copying either array."""
    if a.shape != b.shape or a.dtype != b.dtype or a.dtype.itemsize != 8:
        return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()
    return bool(np.array_equal(a.view(np.uint64), b.view(np.uint64)))


def is_identity(cov: np.ndarray) -> bool:
    """``np.array_equal(cov, np.eye(n))`` for a square ``cov``, without building the identity."""
    n = cov.shape[0]
    return bool(np.count_nonzero(cov) == n and (np.diagonal(cov) == 1.0).all())
