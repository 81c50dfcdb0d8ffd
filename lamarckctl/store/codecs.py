"""Array codecs of the store: vectors as raw little-endian float64, covariances compactly.

Vectors (means, evolution paths, best parameters) are stored exactly: the raw bytes of a
little-endian float64 array, with the dtype (``<f8``) and length in their own columns.

A covariance matrix C (n, n) is the big item: 38 MB as float64 at n = 2172, for every
individual. Over one lifetime C moves little from the identity (|C − I| < 1e-4 measured), so the
default codec keeps only the upper triangle (diagonal included) of C − I, as float32, deflated
with zlib. Decoding mirrors the triangle, so the result is exactly symmetric, and each element is
within ``2**-24 · |C − I|`` (plus one float64 rounding) of the original: about 6e-12 when
|C − I| < 1e-4. ``dense-f64`` stores C exactly for those who want bit-identical matrices.

Codec names (the ``cma_state.cov_codec`` column):

- ``triu-delta-f32-zlib`` (default): zlib(float32 upper triangle of C − I), row-major.
- ``triu-delta-f32``: the same bytes without zlib.
- ``dense-f64``: the whole C as little-endian float64, row-major.
"""

from __future__ import annotations

import zlib

import numpy as np

from lamarckctl.errors import StoreError

__all__ = [
    "VECTOR_DTYPE",
    "COV_CODECS",
    "DEFAULT_COV_CODEC",
    "encode_vector",
    "decode_vector",
    "encode_cov",
    "decode_cov",
    "cov_tolerance",
]

#: How vectors are stored: little-endian float64, exact.
VECTOR_DTYPE = "<f8"
COV_CODECS: tuple[str, ...] = ("triu-delta-f32-zlib", "triu-delta-f32", "dense-f64")
DEFAULT_COV_CODEC = "triu-delta-f32-zlib"

# Level 1: the float32 mantissas barely deflate, so higher levels cost time for nothing; the
# level mostly matters for the long zero runs of unchanged (identity) blocks, which any level
# squeezes to almost nothing.
_ZLIB_LEVEL = 1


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


def encode_cov(cov: np.ndarray, codec: str = DEFAULT_COV_CODEC) -> bytes:
    """Encode a covariance matrix (n, n) with the named codec.

    Only the upper triangle is read by the ``triu-*`` codecs: C is symmetric by construction.
    """
    c = _check_square(cov)
    if codec == "dense-f64":
        return c.astype("<f8", copy=False).tobytes()
    if codec in ("triu-delta-f32", "triu-delta-f32-zlib"):
        n = c.shape[0]
        iu = np.triu_indices(n)
        delta = c[iu]
        delta[np.arange(n) * n - (np.arange(n) * (np.arange(n) - 1)) // 2] -= 1.0
        raw = delta.astype("<f4").tobytes()
        return zlib.compress(raw, _ZLIB_LEVEL) if codec.endswith("-zlib") else raw
    raise ValueError(f"unknown covariance codec {codec!r}; expected one of {', '.join(COV_CODECS)}")


def decode_cov(data: bytes, n: int, codec: str) -> np.ndarray:
    """Decode a covariance matrix (n, n) float64 stored with ``codec``.

    Raises:
        StoreError: unknown codec, or bytes that do not decode to an (n, n) matrix.
    """
    if codec == "dense-f64":
        if len(data) != n * n * 8:
            raise StoreError(f"stored covariance has {len(data)} bytes, expected {n * n * 8}")
        return np.frombuffer(data, dtype="<f8").reshape(n, n).astype(np.float64)
    if codec in ("triu-delta-f32", "triu-delta-f32-zlib"):
        if codec.endswith("-zlib"):
            try:
                data = zlib.decompress(data)
            except zlib.error as exc:
                raise StoreError(f"stored covariance does not inflate ({exc})") from None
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
    raise StoreError(
        f"unknown covariance codec {codec!r} in the store; this lamarckctl reads "
        f"{', '.join(COV_CODECS)}"
    )


def cov_tolerance(cov: np.ndarray, codec: str) -> float:
    """The largest element-wise error :func:`decode_cov` may make on ``cov`` with ``codec``.

    ``2**-24 · max|C − I| + 2**-52 · max|C|`` for the float32 codecs (float32 rounding of the
    delta, then one float64 addition), 0 for ``dense-f64``.
    """
    if codec == "dense-f64":
        return 0.0
    c = _check_square(cov)
    delta = np.abs(c - np.eye(c.shape[0]))
    return float(2.0**-24 * delta.max(initial=0.0) + 2.0**-52 * np.abs(c).max(initial=0.0))
