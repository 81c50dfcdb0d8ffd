"""Inheritance of the CMA-ES distribution (SPEC §6): Darwinian default, Lamarckian mapping."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.body import Body, Face, ModuleType, Node
from lamarckctl.body.examples import example
from lamarckctl.body.operators import mutate, random_tree
from lamarckctl.brain import BrainLayout
from lamarckctl.errors import ConfigError
from lamarckctl.evolve.inheritance import (
    choose_donor,
    correspondence,
    inherit,
    sigma_blend,
)
from lamarckctl.learn import CmaState

SIGMA0 = 0.5


def _viable_body(seed: int) -> Body:
    rng = np.random.default_rng(seed)
    while True:
        body = random_tree(int(rng.integers(3, 5)), rng)
        if body.viable:
            return body


def _donor_state(body: Body, seed: int, jv: bool = False, sigma: float = 0.3) -> CmaState:
    """A distinctive state: random mean, paths, and a dense, diagonally dominant (SPD) C."""
    n = BrainLayout(body.n_hinges, jv).n_params
    r = np.random.default_rng(seed)
    s = r.uniform(-0.01, 0.01, (n, n))
    cov = (s + s.T) / 2
    cov[np.diag_indices(n)] = 1.0 + np.abs(cov).sum(axis=1) + r.uniform(0, 1, n)
    return CmaState(r.uniform(-1, 1, n), sigma, cov, r.normal(size=n), r.normal(size=n), 50)


def _hinge_indices(body: Body, hinges: list[int], jv: bool = False) -> np.ndarray:
    lay = BrainLayout(body.n_hinges, jv)
    return np.concatenate([lay.hinge_param_indices(j) for j in hinges])


@pytest.mark.parametrize("jv", [False, True])
@pytest.mark.parametrize("name", ["gecko", "spider", "snake"])
def test_identical_body_inherits_the_identical_state(name: str, jv: bool) -> None:
    body = example(name)
    donor = _donor_state(body, 1, jv)
    out = inherit(body, body, donor, mode="lamarck", sigma0=SIGMA0, joint_velocity_inputs=jv)
    assert np.array_equal(out.mean, donor.mean)
    assert np.array_equal(out.cov, donor.cov)
    assert out.sigma == donor.sigma  # alpha = 0
    assert not out.p_sigma.any() and not out.p_c.any()
    assert out.generation == 0 and out.rng_state is None


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), jv=st.booleans())
def test_mapped_state_of_a_mutated_child(seed: int, jv: bool) -> None:
    donor = _viable_body(seed)
    rng = np.random.default_rng(seed + 1)
    child = mutate(donor, rng)
    while not child.viable:
        child = mutate(donor, rng)
    ds = _donor_state(donor, seed, jv)
    out = inherit(child, donor, ds, mode="lamarck", sigma0=SIGMA0, joint_velocity_inputs=jv)
    d_o = BrainLayout(child.n_hinges, jv).n_params
    d_p = ds.dim
    assert out.mean.shape == (d_o,) and out.cov.shape == (d_o, d_o)
    assert out.p_sigma.shape == (d_o,) and not out.p_sigma.any() and not out.p_c.any()
    assert out.sigma == pytest.approx((1 - abs(d_o - d_p) / d_o) * ds.sigma
                                      + abs(d_o - d_p) / d_o * SIGMA0)  # fmt: skip

    ic, ip = correspondence(child, donor, joint_velocity_inputs=jv)
    other = np.setdiff1d(np.arange(d_o), ic)
    # Corresponding entries come from the donor, the rest is the default.
    assert np.array_equal(out.mean[ic], ds.mean[ip])
    assert not out.mean[other].any()
    assert np.array_equal(out.cov[np.ix_(ic, ic)], ds.cov[np.ix_(ip, ip)])
    assert np.array_equal(out.cov[np.ix_(other, other)], np.eye(other.size))
    assert not out.cov[np.ix_(ic, other)].any()
    assert np.array_equal(out.cov, out.cov.T)
    # Shared parameters and every hinge with a signature in the donor correspond.
    shared = BrainLayout(child.n_hinges, jv).shared_param_indices()
    assert np.isin(shared, ic).all()
    donor_sigs = set(donor.hinge_signatures())
    for j, sig in enumerate(child.hinge_signatures()):
        owned = BrainLayout(child.n_hinges, jv).hinge_param_indices(j)
        assert np.isin(owned, ic).all() == (sig in donor_sigs)
        assert np.isin(owned, ic).any() == (sig in donor_sigs)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), pick=st.integers(0, 11), jv=st.booleans())
def test_removing_a_hinge_drops_exactly_its_rows_and_columns(seed, pick, jv) -> None:
    donor = _viable_body(seed)
    paths = donor.hinge_paths()
    cut = paths[pick % len(paths)]
    child = donor.replace(cut, None)
    if child.n_hinges < 1:
        return
    removed = [j for j, p in enumerate(paths) if p[: len(cut)] == cut]  # the hinge and below
    assert len(removed) == donor.n_hinges - child.n_hinges
    ds = _donor_state(donor, seed, jv)
    out = inherit(child, donor, ds, mode="lamarck", sigma0=SIGMA0, joint_velocity_inputs=jv)
    keep = np.setdiff1d(np.arange(ds.dim), _hinge_indices(donor, removed, jv))
    assert np.array_equal(out.mean, ds.mean[keep])
    assert np.array_equal(out.cov, ds.cov[np.ix_(keep, keep)])


def test_the_mapped_covariance_is_positive_definite() -> None:
    # A dense SPD donor C with strong correlations (not diagonally dominant).
    donor, child = example("spider"), example("gecko")
    n = BrainLayout(donor.n_hinges).n_params
    r = np.random.default_rng(0)
    u = r.normal(size=(n, 5))
    cov = 0.05 * np.eye(n) + u @ u.T / 5
    ds = CmaState(np.zeros(n), 0.3, cov, np.zeros(n), np.zeros(n))
    out = inherit(child, donor, ds, mode="lamarck")
    np.linalg.cholesky(out.cov)  # raises if not positive definite
    ic, _ = correspondence(child, donor)
    assert ic.size < out.dim  # the check covered a real mix of mapped and default entries


def test_hinge_correspondence_is_by_path_signature() -> None:
    # Rolling the front-left hinge of the gecko changes its signature (and its subtree's).
    gecko = example("gecko")
    path = (Face.LEFT,)
    node = gecko.get(path)
    assert node.type is ModuleType.HINGE
    rolled = gecko.replace(path, Node(node.type, (node.rotation + 45) % 360, node.children))
    ds = _donor_state(gecko, 3)
    out = inherit(rolled, gecko, ds, mode="lamarck")
    j = gecko.hinge_paths().index(path)
    lay = BrainLayout(gecko.n_hinges)
    own = lay.hinge_param_indices(j)
    assert not out.mean[own].any()
    assert np.array_equal(out.cov[np.ix_(own, own)], np.eye(own.size))
    others = np.setdiff1d(np.arange(ds.dim), own)
    assert np.array_equal(out.mean[others], ds.mean[others])  # same h: same layout
    assert out.sigma == ds.sigma


def test_sigma_blend_formula() -> None:
    d_gecko, d_spider = 1392 + 65 * 6, 1392 + 65 * 8
    assert sigma_blend(0.2, d_gecko, d_spider, 0.5) == pytest.approx(
        (1 - 130 / 1782) * 0.2 + 130 / 1782 * 0.5
    )
    assert sigma_blend(0.2, d_gecko, d_gecko, 0.5) == 0.2
    assert sigma_blend(0.2, 10, 100, 0.5) == 0.5  # alpha capped at 1
    out = inherit(example("gecko"), example("spider"), _donor_state(example("spider"), 2),
                  mode="lamarck", sigma0=0.5)  # fmt: skip
    assert out.sigma == pytest.approx((1 - 130 / 1782) * 0.3 + 130 / 1782 * 0.5)


def test_darwinian_always_starts_from_the_default() -> None:
    body = example("spider")
    out = inherit(body, body, _donor_state(body, 4), mode="darwin", sigma0=0.4)
    n = BrainLayout(body.n_hinges).n_params
    assert out.dim == n and out.sigma == 0.4
    assert not out.mean.any() and np.array_equal(out.cov, np.eye(n))


def test_missing_or_non_viable_donor_gives_the_default() -> None:
    child = example("gecko")
    n = BrainLayout(child.n_hinges).n_params
    weak = Body(Node(ModuleType.CORE, 0, ((Face.FRONT, Node(ModuleType.HINGE)),)))
    assert not weak.viable
    cases = [(None, None), (example("spider"), None), (weak, _donor_state(weak, 0))]
    for donor, state in cases:
        out = inherit(child, donor, state, mode="lamarck")
        assert out.equals(inherit(child, None, None, mode="darwin"))
        assert out.dim == n and out.sigma == SIGMA0 and np.array_equal(out.cov, np.eye(n))


def test_bad_arguments() -> None:
    gecko, spider = example("gecko"), example("spider")
    with pytest.raises(ConfigError, match="inheritance mode 'baldwin'"):
        inherit(gecko, None, None, mode="baldwin")
    with pytest.raises(ValueError, match="donor state has dimension"):
        inherit(gecko, spider, _donor_state(gecko, 0), mode="lamarck")
    with pytest.raises(ValueError, match="no hinges"):
        inherit(Body.core_only(), spider, _donor_state(spider, 0), mode="lamarck")


def test_choose_donor_prefers_the_closer_parent_and_a_on_ties() -> None:
    gecko, spider = example("gecko"), example("spider")
    assert choose_donor(gecko, gecko, spider) == "a"
    assert choose_donor(gecko, spider, gecko) == "b"
    assert choose_donor(gecko, spider, spider) == "a"  # tie
    assert choose_donor(spider, gecko, gecko) == "a"
