"""How many bytes an individual leaves in the store: the model behind projected store sizes.

The constants are measured (``lamarckctl bench store``, and the stores of real runs; see
``docs/store.md``, section "Size"); each is rounded up, so a projection made with them is an
upper bound for the individuals it counts.
"""

from __future__ import annotations

from lamarckctl.store.codecs import COMPACT

__all__ = [
    "ROW_BYTES",
    "CURVE_POINT_BYTES",
    "vector_bytes",
    "lowrank_bytes",
    "dense_bytes",
    "individual_bytes",
]

#: One individual's rows besides its arrays: the individual, parent links, population and
#: archive entries, index entries (measured about 1 kB).
ROW_BYTES = 2_000
#: One learning-curve point (a row of three numbers and its key).
CURVE_POINT_BYTES = 40
#: triu-q10-zlib: bytes per off-diagonal element of a learned C (measured 1.23-1.24).
_Q10_PER_ELEMENT = 1.25
#: triu-delta-f32-zlib: bytes per triangle element of a learned C (measured 3.73).
_F32_ZLIB_PER_ELEMENT = 3.75
#: lowrank-f32: zlib keeps about 86 % of the float32 vectors (their exponents deflate).
_LOWRANK_DEFLATE = 0.88
#: SQLite pages are not filled to the last byte (measured 1-2 % on big blobs).
_PAGE_SLACK = 1.02


def vector_bytes(n: int) -> int:
    """Start and final mean and paths, and the best parameters: 7 float64 vectors of n."""
    return 7 * 8 * n


def lowrank_bytes(n: int, rows: int) -> float:
    """A ``lowrank-f32`` final: ``rows`` float32 vectors of n (deflated), and their weights."""
    return _LOWRANK_DEFLATE * 4 * n * rows + 8 * rows + 12


def dense_bytes(n: int, codec: str) -> float:
    """A learned final C stored whole with ``codec`` (``compact`` means ``triu-q10-zlib``)."""
    if codec in (COMPACT, "triu-q10-zlib"):
        return _Q10_PER_ELEMENT * n * (n - 1) / 2 + 8 * n + 20
    if codec == "triu-delta-f32-zlib":
        return _F32_ZLIB_PER_ELEMENT * n * (n + 1) / 2
    if codec == "triu-delta-f32":
        return 4.0 * n * (n + 1) / 2
    if codec == "dense-f64":
        return 8.0 * n * n
    raise ValueError(f"unknown covariance codec {codec!r}")


def individual_bytes(n: int, final_cov_bytes: float, curve_points: int) -> float:
    """Everything one learned individual stores, with a final covariance of the given size."""
    arrays = vector_bytes(n) + final_cov_bytes
    return _PAGE_SLACK * arrays + ROW_BYTES + CURVE_POINT_BYTES * curve_points
