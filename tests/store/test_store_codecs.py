"""Array codecs: vectors exact, covariances within the documented tolerance and symmetric."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lamarckctl.errors import StoreError
from lamarckctl.store.codecs import (
    DENSE_CODECS,
    cov_tolerance,
    decode_cov,
    decode_vector,
    encode_cov,
    encode_vector,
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
