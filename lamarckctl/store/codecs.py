"""Array codecs of the store: vectors as raw little-endian float64, covariances compactly.

Vectors (means, evolution paths, best parameters) are stored exactly: the raw bytes of a
little-endian float64 array, with the dtype (``<f8``) and length in their own columns.

A covariance matrix C (n, n) is the big item: 38 MB as float64 at n = 2172. What the store keeps
of it depends on where it comes from (the ``cma_state.cov_codec`` column names it per matrix):

- ``identity``, ``inherited`` (start states): nothing. A start C is the identity, or the donor's
  stored final C mapped by SPEC §6; the store rebuilds it, bit for bit
  (:mod:`lamarckctl.store.covariance`).
- ``lowrank-f32`` (final states): the lifetime's change of C, ``C = scale * C_start + V^T diag(w)
  V`` with the vectors V as float32 (byte-shuffled, zlib) and scale and w as float64
  (:func:`encode_update`). Over a short lifetime V has (popsize + 1) x generations rows, far
  fewer than n. Within ``2**-22 * max_i sum_k |w_k| V_ki**2 + 2**-40 * max|C|`` of the
  lifetime's C (checked when written), about 1e-12 at these dimensions.
- ``triu-q10-zlib`` (dense; the compact default when the factored form is not smaller): the
  diagonal as float64 (exact) and the strict upper triangle quantised to a step of
  ``2**-9 * max_{i != j} |C_ij|``, so each off-diagonal element is within
  ``2**-10 * max_{i != j} |C_ij|`` (plus one float64 rounding). The integers are little-endian
  int16, byte-shuffled (all low bytes, then all high bytes) and deflated.
- ``triu-delta-f32-zlib`` (the default before the compact encodings), ``triu-delta-f32``: the
  upper triangle of C − I as float32 (deflated, or raw); each element within
  ``2**-24 * max|C − I| + 2**-52 * max|C|``.
- ``dense-f64``: the whole C as little-endian float64, exact.

What a store is told to write (the config key ``store.codec``) is one of :data:`COV_CODECS`:
``compact`` (the default: per matrix the smaller of ``lowrank-f32`` and ``triu-q10-zlib``), or
one of the older dense codecs, which are then used for every stored matrix as before.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from lamarckctl.errors import StoreError
from lamarckctl.learn.state import CovUpdate

__all__ = [
    "VECTOR_DTYPE",
    "COV_CODECS",
    "DEFAULT_COV_CODEC",
    "COMPACT",
    "DENSE_CODECS",
    "LOWRANK_CODEC",
    "IDENTITY_CODEC",
    "INHERITED_CODEC",
    "STORED_CODECS",
    "encode_vector",
    "decode_vector",
    "encode_cov",
    "decode_cov",
    "encode_update",
    "decode_update",
    "update_tolerance",
    "cov_tolerance",
    "encode_cov_measured",
]

#: How vectors are stored: little-endian float64, exact.
VECTOR_DTYPE = "<f8"
#: The compact policy: per matrix, the factored form when it is smaller, else ``triu-q10-zlib``.
COMPACT = "compact"
#: Self-contained encodings of a whole matrix (what :func:`encode_cov` writes).
DENSE_CODECS: tuple[str, ...] = (
    "triu-q10-zlib",
    "triu-delta-f32-zlib",
    "triu-delta-f32",
    "dense-f64",
)
#: What a store can be told to write (``store.codec``); existing experiments keep theirs.
COV_CODECS: tuple[str, ...] = (COMPACT, "triu-delta-f32-zlib", "triu-delta-f32", "dense-f64")
DEFAULT_COV_CODEC = COMPACT
LOWRANK_CODEC = "lowrank-f32"
IDENTITY_CODEC = "identity"
INHERITED_CODEC = "inherited"
#: Every value the ``cma_state.cov_codec`` column can hold.
STORED_CODECS: tuple[str, ...] = (*DENSE_CODECS, LOWRANK_CODEC, IDENTITY_CODEC, INHERITED_CODEC)

# Level 1: the float32 mantissas and the low bytes of the quantised values barely deflate, so
# higher levels cost time for little; zlib still squeezes the long zero runs of identity blocks
# and the few distinct high bytes.
_ZLIB_LEVEL = 1
# triu-q10-zlib: the off-diagonal elements are rounded to multiples of max|C_ij| / 2**9, i.e.
# integers in [-512, 512].
_Q_BITS = 10
_Q_HEADER = struct.Struct("<d")  # the quantisation step
_UPDATE_HEADER = struct.Struct("<Id")  # rows r, scale


def encode_vector(values: np.ndarray) -> bytes:
    """The raw little-endian float64 bytes of a 1-d array (exact)."""
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim != 1:
        raise ValueError(f"expected a vector, got shape {arr.shape}")
    return arr.astype(VECTOR_DTYPE, copy=False).tobytes()


def decode_vector(data: bytes, n: int, dtype: str = VECTOR_DTYPE) -> np.ndarray:
    """The inverse of :func:`encode_vector`; ``n`` is the expected length.

    Raises:
        StoreError: the byte count does not match ``n`` values of ``dtype``.
    """
    dt = np.dtype(dtype)
    if len(data) != n * dt.itemsize:
        raise StoreError(
            f"stored vector has {len(data)} bytes, expected {n} values of {dtype}: "
            "the store is damaged"
        )
    return np.frombuffer(data, dtype=dt).astype(np.float64)


def _check_square(cov: np.ndarray) -> np.ndarray:
    c = np.asarray(cov, dtype=np.float64)
    if c.ndim != 2 or c.shape[0] != c.shape[1]:
        raise ValueError(f"a covariance must be square, got shape {c.shape}")
    return c


def _shuffle(arr: np.ndarray) -> bytes:
    """The bytes of ``arr`` grouped by significance (byte 0 of every value, then byte 1, ...)."""
    size = arr.dtype.itemsize
    return np.ascontiguousarray(arr).view(np.uint8).reshape(-1, size).T.tobytes()


def _unshuffle(data: bytes, dtype: str) -> np.ndarray:
    size = np.dtype(dtype).itemsize
    raw = np.frombuffer(data, dtype=np.uint8)
    if raw.size % size:
        raise StoreError(f"stored covariance has {raw.size} bytes, not a whole number of {dtype}")
    return np.ascontiguousarray(raw.reshape(size, -1).T).view(dtype).ravel()


def _inflate(data: bytes) -> bytes:
    try:
        return zlib.decompress(data)
    except zlib.error as exc:
        raise StoreError(f"stored covariance does not inflate ({exc})") from None


def _q_step(off: np.ndarray) -> float:
    top = float(np.abs(off).max(initial=0.0))
    return top / 2.0 ** (_Q_BITS - 1) if top > 0 else 0.0


def encode_cov(cov: np.ndarray, codec: str = "triu-q10-zlib") -> bytes:
    """Encode a covariance matrix (n, n) with one of the :data:`DENSE_CODECS`.

    Only the upper triangle is read by the ``triu-*`` codecs: C is symmetric by construction.
    ``triu-q10-zlib`` needs a finite C.
    """
    return encode_cov_measured(cov, codec)[0]


def encode_cov_measured(cov: np.ndarray, codec: str = "triu-q10-zlib") -> tuple[bytes, float]:
    """:func:`encode_cov`, and the largest element-wise error :func:`decode_cov` will make.

    The error is computed with the decoder's own arithmetic, without decoding the matrix.
    """
    c = _check_square(cov)
    n = c.shape[0]
    if codec == "dense-f64":
        return c.astype("<f8", copy=False).tobytes(), 0.0
    if codec in ("triu-delta-f32", "triu-delta-f32-zlib"):
        iu = np.triu_indices(n)
        upper = c[iu]
        diag = np.arange(n) * n - (np.arange(n) * (np.arange(n) - 1)) // 2
        delta = upper.copy()
        delta[diag] -= 1.0
        f32 = delta.astype("<f4")
        back = f32.astype(np.float64)
        back[diag] += 1.0
        err = float(np.abs(back - upper).max(initial=0.0))
        raw = f32.tobytes()
        return (zlib.compress(raw, _ZLIB_LEVEL) if codec.endswith("-zlib") else raw), err
    if codec == "triu-q10-zlib":
        if not np.all(np.isfinite(c)):
            raise ValueError("triu-q10-zlib needs a finite covariance")
        off = c[np.triu_indices(n, 1)]
        step = _q_step(off)
        q = np.rint(off / step) if step > 0 else np.zeros_like(off)
        err = float(np.abs(q * step - off).max(initial=0.0))
        body = np.diagonal(c).astype("<f8").tobytes() + _shuffle(q.astype("<i2"))
        return _Q_HEADER.pack(step) + zlib.compress(body, _ZLIB_LEVEL), err
    raise ValueError(
        f"unknown covariance codec {codec!r}; expected one of {', '.join(DENSE_CODECS)}"
    )


def decode_cov(data: bytes, n: int, codec: str) -> np.ndarray:
    """Decode a covariance matrix (n, n) float64 stored with one of the :data:`DENSE_CODECS`.

    Raises:
        StoreError: unknown codec, or bytes that do not decode to an (n, n) matrix.
    """
    if codec == "dense-f64":
        if len(data) != n * n * 8:
            raise StoreError(f"stored covariance has {len(data)} bytes, expected {n * n * 8}")
        return np.frombuffer(data, dtype="<f8").reshape(n, n).astype(np.float64)
    if codec in ("triu-delta-f32", "triu-delta-f32-zlib"):
        if codec.endswith("-zlib"):
            data = _inflate(data)
        m = n * (n + 1) // 2
        if len(data) != m * 4:
            raise StoreError(f"stored covariance has {len(data)} bytes, expected {m * 4}")
        c = np.zeros((n, n))
        iu = np.triu_indices(n)
        c[iu] = np.frombuffer(data, dtype="<f4")
        # Mirror the strict upper triangle; the result is symmetric to the last bit.
        c = c + np.triu(c, 1).T
        c[np.diag_indices(n)] += 1.0
        return c
    if codec == "triu-q10-zlib":
        if len(data) < _Q_HEADER.size:
            raise StoreError(f"stored covariance has {len(data)} bytes, too few for {codec}")
        (step,) = _Q_HEADER.unpack_from(data)
        body = _inflate(data[_Q_HEADER.size :])
        m = n * (n - 1) // 2
        if len(body) != 8 * n + 2 * m:
            raise StoreError(f"stored covariance has {len(body)} bytes, expected {8 * n + 2 * m}")
        q = _unshuffle(body[8 * n :], "<i2")
        c = np.zeros((n, n))
        c[np.triu_indices(n, 1)] = q * step
        c += c.T  # the strict triangles mirror each other exactly
        c[np.diag_indices(n)] = np.frombuffer(body[: 8 * n], dtype="<f8")
        return c
    raise StoreError(
        f"unknown covariance codec {codec!r} in the store; this lamarckctl reads "
        f"{', '.join(STORED_CODECS)}"
    )


def encode_update(update: CovUpdate) -> bytes:
    """The ``lowrank-f32`` bytes of a lifetime's change of C (vectors rounded to float32).

    Layout: rows r (uint32) and scale (float64), the r weights (float64), then zlib of the
    byte-shuffled float32 vectors (r, n), row-major; all little-endian.
    """
    v = np.asarray(update.vectors, dtype=np.float64)
    w = np.asarray(update.weights, dtype=np.float64)
    if v.ndim != 2 or w.shape != (v.shape[0],):
        raise ValueError(
            f"an update needs vectors (r, n) and weights (r,), got {v.shape}, {w.shape}"
        )
    head = _UPDATE_HEADER.pack(v.shape[0], float(update.scale)) + w.astype("<f8").tobytes()
    return head + zlib.compress(_shuffle(v.astype("<f4")), _ZLIB_LEVEL)


def decode_update(data: bytes, n: int) -> CovUpdate:
    """The inverse of :func:`encode_update` (vectors as float64 of the stored float32).

    Raises:
        StoreError: bytes that do not decode to an update of dimension ``n``.
    """
    if len(data) < _UPDATE_HEADER.size:
        raise StoreError(f"stored covariance has {len(data)} bytes, too few for {LOWRANK_CODEC}")
    r, scale = _UPDATE_HEADER.unpack_from(data)
    at = _UPDATE_HEADER.size + 8 * r
    if len(data) < at:
        raise StoreError(f"stored covariance has {len(data)} bytes, too few for {r} weights")
    weights = np.frombuffer(data[_UPDATE_HEADER.size : at], dtype="<f8").astype(np.float64)
    vectors = _unshuffle(_inflate(data[at:]), "<f4")
    if vectors.size != r * n:
        raise StoreError(
            f"stored covariance holds {vectors.size} vector elements, expected {r} x {n}"
        )
    return CovUpdate(
        scale=float(scale), vectors=vectors.reshape(r, n).astype(np.float64), weights=weights
    )


def update_tolerance(update: CovUpdate, cov: np.ndarray) -> float:
    """The error ``lowrank-f32`` allows on ``cov``: float32 vectors plus float64 rounding.

    Rounding a vector element to float32 changes each product ``v_i v_j`` by at most
    ``2**-23 |v_i v_j|`` (plus a float32 rounding squared); summed over the weighted rows and
    bounded by Cauchy–Schwarz, the change of C_ij is at most ``2**-23 max_i sum_k |w_k| v_ki**2``.
    Twice that, plus ``2**-40 max|C|`` for the float64 sums and the engine's rebuilds of C from
    its eigendecomposition (measured: below 1e-14 at n = 2172), is what the store accepts.
    """
    v = np.asarray(update.vectors, dtype=np.float64)
    w = np.abs(np.asarray(update.weights, dtype=np.float64))
    spread = float((w @ v**2).max(initial=0.0))
    return 2.0**-22 * spread + 2.0**-40 * float(np.abs(cov).max(initial=0.0))


def cov_tolerance(cov: np.ndarray, codec: str) -> float:
    """The largest element-wise error :func:`decode_cov` may make on ``cov`` with ``codec``.

    - ``triu-q10-zlib``, and ``compact`` for a matrix without a factored form (a factored one is
      held to :func:`update_tolerance` instead): ``2**-10 max_{i != j} |C_ij| + 2**-52 max|C|``
      (the diagonal is exact);
    - the float32 codecs: ``2**-24 max|C − I| + 2**-52 max|C|`` (float32 rounding of the delta,
      then one float64 addition);
    - ``dense-f64``: 0.
    """
    if codec == "dense-f64":
        return 0.0
    c = _check_square(cov)
    top = float(np.abs(c).max(initial=0.0))
    if codec in ("triu-q10-zlib", COMPACT):
        off = np.abs(c - np.diag(np.diagonal(c)))
        return float(2.0**-_Q_BITS * off.max(initial=0.0) + 2.0**-52 * top)
    delta = np.abs(c - np.eye(c.shape[0]))
    return float(2.0**-24 * delta.max(initial=0.0) + 2.0**-52 * top)
