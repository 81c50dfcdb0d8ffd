"""studies/transfer/design.py: donors, children spanning D, keys and starts."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lamarckctl.body.descriptors import descriptor_distance, descriptors
from lamarckctl.body.operators import mutate
from lamarckctl.config import LearningSettings
from lamarckctl.evolve.inheritance import inherit_lamarck
from lamarckctl.learn.state import default_state
from lamarckctl.seeding import rng_for
from lamarckctl.workers.lifetime import default_start_state
from studies.transfer import design as ds
from studies.transfer.design import Design


def test_donors_are_viable_and_a_function_of_seed_and_index():
    design = Design()
    bodies = [ds.donor_body(design, d) for d in range(8)]
    assert all(b.viable for b in bodies)
    assert len({b.hash for b in bodies}) == 8
    assert ds.donor_body(design, 3) == bodies[3]
    assert ds.donor_body(dataclasses.replace(design, root_seed=2), 3) != bodies[3]


def test_a_chain_is_successive_real_mutations():
    design = Design(chains=1, crossovers=0)
    donor = ds.donor_body(design, 0)
    rng = rng_for(design.root_seed, 0, 0, "transfer_mutation")
    body, expected = donor, []
    for _ in range(design.chain_steps):
        body = mutate(body, rng)
        expected.append(body)
    got = ds.candidates(design, 0, donor)
    # Every viable, new body of the chain, in order (repeats and non-viable ones dropped).
    seen, want = set(), []
    for b in expected:
        if b.viable and b.hash not in seen:
            seen.add(b.hash)
            want.append(b)
    assert [c.body for c in got] == want
    assert all(c.operator == "mutation" for c in got)


def test_children_span_the_strata_and_record_their_distance():
    design = Design()
    counts = np.zeros(design.n_strata, dtype=int)
    for d in range(10):
        donor = ds.donor_body(design, d)
        children = ds.choose_children(design, d, donor)
        assert [c.index for c in children] == [0, 1, 2, 3]
        assert len({c.body.hash for c in children}) == 4  # four different bodies
        for c in children:
            assert c.distance == descriptor_distance(descriptors(donor), descriptors(c.body))
            assert c.body.viable
            counts[ds.stratum(c.distance, design.edges)] += 1
    # One child per stratum whenever the operators reach it: most strata are filled.
    assert (counts >= 8).all(), counts


def test_children_do_not_depend_on_the_campaign_size():
    small, big = Design(n_donors=2, children=2), Design(n_donors=40)
    donor = ds.donor_body(small, 1)
    a = ds.choose_children(small, 1, donor)
    b = ds.choose_children(big, 1, donor)
    assert [c.body for c in a] == [c.body for c in b[:2]]


def test_strata_are_closed_on_the_right():
    edges = (0.15, 0.3, 0.45)
    assert [ds.stratum(x, edges) for x in (0.0, 0.15, 0.150001, 0.3, 0.45, 0.9)] == [
        0, 0, 1, 1, 2, 3,
    ]  # fmt: skip


def test_keys_separate_donors_and_children():
    assert ds.donor_key(3) == (3, 0)
    assert ds.child_key(3, 0) == (3, 1) and ds.child_key(3, 3) == (3, 4)


def test_the_random_start_is_the_librarys_random_start_of_the_childs_key():
    design = Design()
    learning = LearningSettings(start_mean="random")
    key = ds.child_key(2, 1)
    lib = default_start_state(learning, design.root_seed, key, 1652)
    got = ds.random_start(design, 2, 1, 1652)
    assert np.array_equal(got, lib.mean)
    assert got.min() >= -1.0 and got.max() <= 1.0


def test_mapped_starts_are_the_libraries_lamarckian_start_and_the_best_mapped():
    design = Design()
    donor = ds.donor_body(design, 0)
    child = ds.choose_children(design, 0, donor)[0].body
    dim = ds.BrainLayout(donor.n_hinges).n_params
    rng = np.random.default_rng(0)
    final = dataclasses.replace(default_state(dim, 0.4), mean=rng.normal(size=dim))
    best = rng.normal(size=dim)
    start, best_mapped = ds.mapped_starts(child, donor, final, best, 0.5)
    ref = inherit_lamarck(child, donor, final, sigma0=0.5)
    assert np.array_equal(start.mean, ref.mean) and start.sigma == ref.sigma
    ref_best = inherit_lamarck(child, donor, final, sigma0=0.5, mean_from=best)
    assert np.array_equal(best_mapped, ref_best.mean)
    share = ds.mapped_share(child, donor)
    assert 0.0 < share <= 1.0
    assert np.count_nonzero(best_mapped) == pytest.approx(share * best_mapped.size, abs=0)


def test_the_design_round_trips_and_checks_its_arguments():
    design = Design(n_donors=5, edges=(0.1, 0.2))
    back = Design.from_json(design.to_json())
    assert back == design
    assert back.same_rows(dataclasses.replace(design, n_donors=40))
    assert not back.same_rows(dataclasses.replace(design, root_seed=9))
    assert [d for d in range(7) if Design(long_every=3).is_long(d)] == [0, 3, 6]
    assert not Design(long_every=0).is_long(0)
    with pytest.raises(ValueError, match="edges"):
        Design(edges=(0.3, 0.1))
    with pytest.raises(ValueError, match="n_donors"):
        Design(n_donors=0)
