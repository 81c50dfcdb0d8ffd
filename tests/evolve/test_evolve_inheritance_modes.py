"""The inheritance modes beyond the paper (docs/inheritance.md): each against its definition."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.body import Body
from lamarckctl.body.examples import example
from lamarckctl.body.operators import mutate, random_tree
from lamarckctl.brain import BrainLayout
from lamarckctl.conditions import INHERITANCES
from lamarckctl.errors import ConfigError
from lamarckctl.evolve.inheritance import (
    INHERITANCE_MODES,
    correspondence,
    inherit,
    inherit_best,
    inherit_gated,
    inherit_lamarck,
    inherit_mean,
    inherit_scaled,
    inherited_cov,
    mapped_vector,
    scaled_start,
    transfer_weight,
)
from lamarckctl.learn import CmaState
from lamarckctl.learn.state import default_state

SIGMA0 = 0.5
JV = st.booleans()
SEEDS = st.integers(0, 2**32 - 1)
# Descriptor distances lie in [0, sqrt(8)] (8 descriptors in [0, 1]); test a wider range.
DISTANCES = st.floats(0.0, 5.0, allow_nan=False)


def _viable_body(seed: int) -> Body:
    rng = np.random.default_rng(seed)
    while True:
        body = random_tree(int(rng.integers(3, 5)), rng)
        if body.viable:
            return body


def _pair(seed: int) -> tuple[Body, Body]:
    """(child, donor): a viable donor and a viable mutant of it."""
    donor = _viable_body(seed)
    rng = np.random.default_rng(seed + 1)
    child = mutate(donor, rng)
    while not child.viable:
        child = mutate(donor, rng)
    return child, donor


def _donor_state(body: Body, seed: int, jv: bool = False, sigma: float = 0.3) -> CmaState:
    """A dense SPD C with strong correlations (not diagonally dominant), random mean and paths."""
    n = BrainLayout(body.n_hinges, jv).n_params
    r = np.random.default_rng(seed)
    u = r.normal(size=(n, 6))
    cov = 0.05 * np.eye(n) + u @ u.T / 6
    return CmaState(r.uniform(-1, 1, n), sigma, cov, r.normal(size=n), r.normal(size=n), 50)


def _best(body: Body, seed: int, jv: bool = False) -> np.ndarray:
    return np.random.default_rng(seed + 7).uniform(-2, 2, BrainLayout(body.n_hinges, jv).n_params)


def _same(a: CmaState, b: CmaState) -> None:
    """Bit-for-bit equality of two start states."""
    assert a.mean.tobytes() == b.mean.tobytes()
    assert a.sigma == b.sigma
    assert a.cov.tobytes() == b.cov.tobytes()
    assert a.p_sigma.tobytes() == b.p_sigma.tobytes() and a.p_c.tobytes() == b.p_c.tobytes()
    assert a.generation == b.generation == 0 and a.rng_state is None and b.rng_state is None


def _spd(cov: np.ndarray) -> None:
    assert np.array_equal(cov, cov.T)
    np.linalg.cholesky(cov)  # raises unless positive definite


def test_the_modes_are_the_conditions_inheritances() -> None:
    assert INHERITANCE_MODES == INHERITANCES
    assert INHERITANCES[:2] == ("darwin", "lamarck")
    assert set(INHERITANCES[2:]) == {
        "lamarck-mean",
        "lamarck-best",
        "lamarck-gated",
        "lamarck-scaled",
    }


# -- the weight -----------------------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(d=DISTANCES, threshold=DISTANCES, scale=st.floats(1e-3, 10.0))
def test_transfer_weights_follow_their_definitions(d: float, threshold: float, scale: float):
    w = {m: transfer_weight(m, d, threshold=threshold, scale=scale) for m in INHERITANCES}
    assert w["darwin"] == 0.0
    assert w["lamarck"] == w["lamarck-mean"] == w["lamarck-best"] == 1.0
    assert w["lamarck-gated"] == (1.0 if d <= threshold else 0.0)
    assert w["lamarck-scaled"] == math.exp(-d / scale)
    assert 0.0 <= w["lamarck-scaled"] <= 1.0


def test_the_gate_is_open_exactly_at_the_threshold() -> None:
    t = 0.3
    below, above = np.nextafter(t, 0.0), np.nextafter(t, 1.0)
    assert transfer_weight("lamarck-gated", below, threshold=t, scale=1.0) == 1.0
    assert transfer_weight("lamarck-gated", t, threshold=t, scale=1.0) == 1.0
    assert transfer_weight("lamarck-gated", above, threshold=t, scale=1.0) == 0.0
    # A threshold of 0 passes clones only.
    assert transfer_weight("lamarck-gated", 0.0, threshold=0.0, scale=1.0) == 1.0
    assert transfer_weight("lamarck-gated", 5e-324, threshold=0.0, scale=1.0) == 0.0


def test_a_clone_gets_full_weight_and_the_weight_falls_with_distance() -> None:
    assert transfer_weight("lamarck-scaled", 0.0, threshold=0.0, scale=0.2) == 1.0
    w = [transfer_weight("lamarck-scaled", d, threshold=0.0, scale=0.2) for d in (0.1, 0.2, 0.4)]
    assert w == [math.exp(-0.5), math.exp(-1.0), math.exp(-2.0)]
    assert transfer_weight("lamarck-scaled", 1000.0, threshold=0.0, scale=1.0) == 0.0  # underflow


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"mode": "baldwin"}, ConfigError, "inheritance mode 'baldwin'"),
        ({"mode": "lamarck-gated", "threshold": -0.1}, ConfigError, "inheritance.threshold"),
        ({"mode": "lamarck-scaled", "scale": 0.0}, ConfigError, "inheritance.scale"),
        ({"mode": "lamarck-scaled", "scale": math.inf}, ConfigError, "inheritance.scale"),
        ({"mode": "lamarck-gated", "distance": None}, ValueError, "needs the donor"),
        ({"mode": "lamarck-scaled", "distance": -1.0}, ValueError, "finite and >= 0"),
        ({"mode": "lamarck-scaled", "distance": math.nan}, ValueError, "finite and >= 0"),
    ],
)
def test_bad_weight_arguments(kwargs, error, match) -> None:
    args = {"distance": 0.1, "threshold": 0.2, "scale": 0.2, **kwargs}
    mode = args.pop("mode")
    with pytest.raises(error, match=match):
        transfer_weight(mode, args["distance"], threshold=args["threshold"], scale=args["scale"])


# -- lamarck-mean ---------------------------------------------------------------------------------
@settings(max_examples=10, deadline=None)
@given(seed=SEEDS, jv=JV)
def test_lamarck_mean_is_lamarck_with_the_identity(seed: int, jv: bool) -> None:
    child, donor = _pair(seed)
    ds = _donor_state(donor, seed, jv)
    full = inherit_lamarck(child, donor, ds, sigma0=SIGMA0, joint_velocity_inputs=jv)
    out = inherit(child, donor, ds, mode="lamarck-mean", sigma0=SIGMA0, joint_velocity_inputs=jv)
    _same(out, inherit_mean(child, donor, ds, sigma0=SIGMA0, joint_velocity_inputs=jv))
    assert out.mean.tobytes() == full.mean.tobytes() and out.sigma == full.sigma
    assert np.array_equal(out.cov, np.eye(out.dim))
    assert out.mean.any()  # a learned mean really arrived


# -- lamarck-best ---------------------------------------------------------------------------------
@settings(max_examples=10, deadline=None)
@given(seed=SEEDS, jv=JV)
def test_lamarck_best_maps_the_best_parameters_and_keeps_sigma_and_c(seed: int, jv: bool):
    child, donor = _pair(seed)
    ds, best = _donor_state(donor, seed, jv), _best(donor, seed, jv)
    full = inherit_lamarck(child, donor, ds, sigma0=SIGMA0, joint_velocity_inputs=jv)
    out = inherit(
        child, donor, ds, mode="lamarck-best", sigma0=SIGMA0, joint_velocity_inputs=jv,
        best_params=best,
    )  # fmt: skip
    _same(out, inherit_best(child, donor, ds, best, sigma0=SIGMA0, joint_velocity_inputs=jv))
    ic, ip = correspondence(child, donor, joint_velocity_inputs=jv)
    assert np.array_equal(out.mean[ic], best[ip])
    assert not np.delete(out.mean, ic).any()
    assert not np.array_equal(out.mean, full.mean)  # the best, not the final mean
    assert out.sigma == full.sigma and out.cov.tobytes() == full.cov.tobytes()


def test_lamarck_best_of_an_unchanged_body_starts_at_the_best_parameters() -> None:
    body = example("spider")
    ds, best = _donor_state(body, 3), _best(body, 3)
    out = inherit(body, body, ds, mode="lamarck-best", best_params=best)
    assert np.array_equal(out.mean, best) and np.array_equal(out.cov, ds.cov)
    assert out.sigma == ds.sigma


def test_lamarck_best_without_best_parameters_is_the_default_and_checks_their_shape() -> None:
    gecko, spider = example("gecko"), example("spider")
    ds = _donor_state(spider, 1)
    out = inherit(gecko, spider, ds, mode="lamarck-best", best_params=None)
    _same(out, default_state(out.dim, SIGMA0))
    with pytest.raises(ValueError, match="donor vector to inherit has shape"):
        inherit(gecko, spider, ds, mode="lamarck-best", best_params=_best(gecko, 1))


# -- lamarck-gated --------------------------------------------------------------------------------
@settings(max_examples=15, deadline=None)
@given(seed=SEEDS, jv=JV, d=DISTANCES, threshold=DISTANCES)
def test_lamarck_gated_is_lamarck_within_the_threshold_else_the_default(
    seed: int, jv: bool, d: float, threshold: float
) -> None:
    child, donor = _pair(seed)
    ds = _donor_state(donor, seed, jv)
    out = inherit(
        child, donor, ds, mode="lamarck-gated", sigma0=SIGMA0, joint_velocity_inputs=jv,
        distance=d, threshold=threshold,
    )  # fmt: skip
    _same(
        out,
        inherit_gated(
            child, donor, ds, d, threshold=threshold, sigma0=SIGMA0, joint_velocity_inputs=jv
        ),
    )
    if d <= threshold:
        _same(out, inherit_lamarck(child, donor, ds, sigma0=SIGMA0, joint_velocity_inputs=jv))
    else:
        _same(out, default_state(out.dim, SIGMA0))


def test_lamarck_gated_at_the_boundary() -> None:
    child, donor = _pair(11)
    ds = _donor_state(donor, 11)
    full = inherit(child, donor, ds, mode="lamarck")
    at = inherit(child, donor, ds, mode="lamarck-gated", distance=0.25, threshold=0.25)
    over = inherit(
        child, donor, ds, mode="lamarck-gated", distance=np.nextafter(0.25, 1.0), threshold=0.25
    )
    _same(at, full)
    _same(over, default_state(full.dim, SIGMA0))


# -- lamarck-scaled -------------------------------------------------------------------------------
@settings(max_examples=15, deadline=None)
@given(seed=SEEDS, jv=JV, d=DISTANCES, scale=st.floats(1e-2, 5.0))
def test_lamarck_scaled_weights_mean_and_sigma_and_keeps_c(
    seed: int, jv: bool, d: float, scale: float
) -> None:
    child, donor = _pair(seed)
    ds = _donor_state(donor, seed, jv)
    full = inherit_lamarck(child, donor, ds, sigma0=SIGMA0, joint_velocity_inputs=jv)
    out = inherit(
        child, donor, ds, mode="lamarck-scaled", sigma0=SIGMA0, joint_velocity_inputs=jv,
        distance=d, scale=scale,
    )  # fmt: skip
    _same(
        out,
        inherit_scaled(child, donor, ds, d, scale=scale, sigma0=SIGMA0, joint_velocity_inputs=jv),
    )
    w = math.exp(-d / scale)
    np.testing.assert_array_equal(out.mean, w * full.mean)
    assert out.sigma == pytest.approx(w * full.sigma + (1 - w) * SIGMA0, rel=1e-15)
    assert min(full.sigma, SIGMA0) - 1e-15 <= out.sigma <= max(full.sigma, SIGMA0) + 1e-15
    assert out.cov.tobytes() == full.cov.tobytes()


@settings(max_examples=5, deadline=None)
@given(seed=SEEDS, jv=JV)
def test_a_weight_of_one_is_lamarck_and_of_zero_the_default(seed: int, jv: bool) -> None:
    child, donor = _pair(seed)
    ds = _donor_state(donor, seed, jv)
    full = inherit_lamarck(child, donor, ds, sigma0=SIGMA0, joint_velocity_inputs=jv)
    _same(scaled_start(full, 1.0, SIGMA0), full)
    _same(scaled_start(full, 0.0, SIGMA0), default_state(full.dim, SIGMA0))
    # Through the mode: distance 0 (a clone's descriptors) is w = 1, an underflow w = 0.
    kw = dict(sigma0=SIGMA0, joint_velocity_inputs=jv, scale=0.2)
    _same(inherit(child, donor, ds, mode="lamarck-scaled", distance=0.0, **kw), full)
    far = inherit(child, donor, ds, mode="lamarck-scaled", distance=1e3, **kw)
    _same(far, default_state(full.dim, SIGMA0))


def test_a_weight_outside_zero_one_is_refused() -> None:
    state = default_state(4)
    for w in (-0.1, 1.5, math.nan):
        with pytest.raises(ValueError, match="transfer weight"):
            scaled_start(state, w, SIGMA0)


# -- covariances ----------------------------------------------------------------------------------
@settings(max_examples=5, deadline=None)
@given(seed=SEEDS, jv=JV, d=DISTANCES)
def test_every_mode_starts_from_a_symmetric_positive_definite_c(seed: int, jv: bool, d: float):
    child, donor = _pair(seed)
    ds, best = _donor_state(donor, seed, jv), _best(donor, seed, jv)
    mapped = inherited_cov(child, donor, ds.cov, joint_velocity_inputs=jv)
    _spd(mapped)
    eye = np.eye(mapped.shape[0])
    for mode in INHERITANCES:
        out = inherit(
            child, donor, ds, mode=mode, sigma0=SIGMA0, joint_velocity_inputs=jv,
            best_params=best, distance=d, threshold=0.3, scale=0.3,
        )  # fmt: skip
        # The one start C besides I (both SPD): what the store rebuilds, bit for bit, whatever
        # the mode.
        assert np.array_equal(out.cov, eye) or out.cov.tobytes() == mapped.tobytes()


def test_the_mapped_covariance_and_vector_are_those_of_lamarck() -> None:
    child, donor = example("gecko"), example("spider")
    ds = _donor_state(donor, 5)
    full = inherit(child, donor, ds, mode="lamarck")
    assert inherited_cov(child, donor, ds.cov).tobytes() == full.cov.tobytes()
    assert mapped_vector(child, donor, ds.mean).tobytes() == full.mean.tobytes()
    with pytest.raises(ValueError, match="donor covariance has shape"):
        inherited_cov(child, donor, np.eye(3))


@pytest.mark.parametrize("mode", INHERITANCES)
def test_no_donor_state_is_the_default_start_in_every_mode(mode: str) -> None:
    child = example("gecko")
    out = inherit(child, example("spider"), None, mode=mode, distance=0.0, best_params=None)
    _same(out, default_state(out.dim, SIGMA0))
