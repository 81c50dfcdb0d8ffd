"""Array codecs: vectors exact, covariances within the documented tolerance and symmetric;
the compact encodings (10-bit triangle, factored update) at their documented precision."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lamarckctl.errors import StoreError
from lamarckctl.learn.state import CovUpdate
from lamarckctl.store.codecs import (
    DENSE_CODECS,
    cov_tolerance,
    decode_cov,
    decode_update,
    decode_vector,
    encode_cov,
    encode_cov_measured,
    encode_update,
    encode_vector,
    update_tolerance,
)

floats = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, st.integers(0, 50), elements=floats))
def test_vectors_round_trip_bit_exactly(v: np.ndarray) -> None:
    data = encode_vector(v)
    assert len(data) == 8 * v.size
    assert np.array_equal(decode_vector(data, v.size), v)


def test_vectors_are_little_endian_float64() -> None:
    assert encode_vector(np.array([1.0])) == bytes.fromhex("000000000000f03f")
    with pytest.raises(StoreError, match="expected 3 values"):
        decode_vector(b"\0" * 16, 3)


def _spd(n: int, scale: float, seed: int) -> np.ndarray:
    a = np.random.default_rng(seed).normal(scale=np.sqrt(scale), size=(n, n))
    return np.eye(n) * (1 - scale) + a @ a.T / n


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 40),
    log_scale=st.floats(-8, -1),
    seed=st.integers(0, 2**32 - 1),
    codec=st.sampled_from(DENSE_CODECS),
)
def test_covariance_round_trip_within_tolerance_and_symmetric(
    n: int, log_scale: float, seed: int, codec: str
) -> None:
    c = _spd(n, 10.0**log_scale, seed)
    back = decode_cov(encode_cov(c, codec), n, codec)
    assert back.shape == (n, n) and back.dtype == np.float64
    assert np.array_equal(back, back.T)
    err = np.abs(back - c).max()
    assert err <= cov_tolerance(c, codec)
    if codec == "dense-f64":
        assert np.array_equal(back, c)


def test_float32_delta_is_lossless_to_about_1e_12_for_lifetime_sized_changes() -> None:
    # |C - I| < 1e-4 after a lifetime (measured): the float32 delta keeps C to ~6e-12.
    c = _spd(200, 1e-4, 3)
    assert np.abs(c - np.eye(200)).max() < 1e-3
    back = decode_cov(encode_cov(c, "triu-delta-f32"), 200, "triu-delta-f32")
    assert np.abs(back - c).max() < 1e-10
    assert cov_tolerance(c, "triu-delta-f32") < 1e-10


def test_identity_is_exact_and_deflates_to_almost_nothing() -> None:
    n = 500
    data = encode_cov(np.eye(n), "triu-delta-f32-zlib")
    assert len(data) < 5_000  # raw: n(n+1)/2 float32 = 501 kB
    assert np.array_equal(decode_cov(data, n, "triu-delta-f32-zlib"), np.eye(n))
    assert len(encode_cov(np.eye(n), "triu-delta-f32")) == 4 * n * (n + 1) // 2
    assert len(encode_cov(np.eye(n), "dense-f64")) == 8 * n * n


def test_only_the_upper_triangle_is_read() -> None:
    c = np.array([[2.0, 0.5], [99.0, 3.0]])  # the lower triangle is ignored
    back = decode_cov(encode_cov(c, "triu-delta-f32"), 2, "triu-delta-f32")
    assert np.array_equal(back, [[2.0, 0.5], [0.5, 3.0]])


def test_damaged_or_unknown_covariances_are_store_errors() -> None:
    with pytest.raises(StoreError, match="unknown covariance codec 'lz4'"):
        decode_cov(b"", 2, "lz4")
    with pytest.raises(StoreError, match="does not inflate"):
        decode_cov(b"not zlib", 2, "triu-delta-f32-zlib")
    with pytest.raises(StoreError, match="expected 12"):
        decode_cov(zlib.compress(b"\0" * 8), 2, "triu-delta-f32-zlib")
    with pytest.raises(StoreError, match="expected 32"):
        decode_cov(b"\0" * 8, 2, "dense-f64")
    with pytest.raises(ValueError, match="unknown covariance codec"):
        encode_cov(np.eye(2), "lz4")
    with pytest.raises(ValueError, match="must be square"):
        encode_cov(np.zeros((2, 3)))


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 40),
    log_scale=st.floats(-8, -1),
    seed=st.integers(0, 2**32 - 1),
    codec=st.sampled_from(DENSE_CODECS),
)
def test_the_measured_error_is_the_decoders(
    n: int, log_scale: float, seed: int, codec: str
) -> None:
    c = _spd(n, 10.0**log_scale, seed)
    data, err = encode_cov_measured(c, codec)
    assert data == encode_cov(c, codec)
    assert err == float(np.abs(decode_cov(data, n, codec) - c).max())


def test_q10_keeps_the_diagonal_and_rounds_the_rest_to_ten_bits() -> None:
    c = _spd(300, 1e-4, 5)
    data = encode_cov(c, "triu-q10-zlib")
    back = decode_cov(data, 300, "triu-q10-zlib")
    np.testing.assert_array_equal(np.diagonal(back), np.diagonal(c))
    off = np.abs(c - np.diag(np.diagonal(c))).max()
    err = np.abs(back - c).max()
    assert 2.0**-12 * off < err <= 2.0**-10 * off  # really 10 bits: not more, not fewer
    # About 1.2 bytes per triangle element (int16 whose high bytes deflate), not 4 (float32).
    assert len(data) < 1.5 * 300 * 299 / 2 + 8 * 300
    # A diagonal matrix (a default start) is exact.
    d = np.diag(np.linspace(1, 2, 50))
    assert np.array_equal(decode_cov(encode_cov(d, "triu-q10-zlib"), 50, "triu-q10-zlib"), d)
    with pytest.raises(ValueError, match="finite"):
        encode_cov(np.full((2, 2), np.nan), "triu-q10-zlib")


def test_an_update_round_trips_with_float32_vectors() -> None:
    rng = np.random.default_rng(1)
    upd = CovUpdate(scale=0.999_999_7, vectors=rng.normal(size=(9, 30)), weights=rng.normal(size=9))
    back = decode_update(encode_update(upd), 30)
    assert back.scale == upd.scale and np.array_equal(back.weights, upd.weights)
    np.testing.assert_array_equal(back.vectors, upd.vectors.astype(np.float32))
    assert back.vectors.dtype == np.float64
    # Stored once more, float32 vectors come back bit for bit (an inherited chain re-reads them).
    again = decode_update(encode_update(back), 30)
    assert np.array_equal(again.vectors, back.vectors)
    empty = decode_update(encode_update(CovUpdate(1.0, np.zeros((0, 4)), np.zeros(0))), 4)
    assert empty.rank == 0


def test_the_update_tolerance_bounds_float32_vectors() -> None:
    rng = np.random.default_rng(2)
    v = rng.normal(size=(45, 200))
    w = rng.normal(scale=1e-6, size=45)
    exact = np.eye(200) * 0.99 + (v.T * w) @ v
    f32 = v.astype(np.float32).astype(np.float64)
    rounded = np.eye(200) * 0.99 + (f32.T * w) @ f32
    tol = update_tolerance(CovUpdate(0.99, f32, w), exact)
    assert 0 < np.abs(rounded - exact).max() <= tol < 1e-10


def test_damaged_compact_encodings_are_store_errors() -> None:
    with pytest.raises(StoreError, match="too few"):
        decode_cov(b"\0" * 4, 2, "triu-q10-zlib")
    with pytest.raises(StoreError, match="expected 18"):
        decode_cov(b"\0" * 8 + zlib.compress(b"\0" * 10), 2, "triu-q10-zlib")
    good = encode_update(CovUpdate(1.0, np.ones((2, 3)), np.ones(2)))
    with pytest.raises(StoreError, match="expected 2 x 4"):
        decode_update(good, 4)
    with pytest.raises(StoreError, match="does not inflate"):
        decode_update(good[:-3] + b"xyz", 3)
    with pytest.raises(StoreError, match="too few"):
        decode_update(b"\1\0", 3)
