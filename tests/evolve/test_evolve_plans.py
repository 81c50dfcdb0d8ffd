"""Plans of the initial population and of each generation's offspring (SPEC §1.4, §7)."""

import numpy as np
import pytest

from lamarckctl.body.descriptors import descriptors
from lamarckctl.body.distance import tree_edit_distance
from lamarckctl.body.operators import crossover, mutate, random_tree
from lamarckctl.evolve.plans import initial_plans, make_offspring
from lamarckctl.evolve.selection import Contestant, Key, tournaments
from lamarckctl.seeding import Purpose, rng_for


@pytest.fixture(scope="module")
def p0():
    return initial_plans(7, (2, 3, 4), 4)


def _population(plans):
    pop = [Contestant(p.key, float(p.body.n_hinges)) for p in plans]
    return pop, {p.key: p.body for p in plans}


def test_initial_population_has_the_depths_in_order(p0):
    assert [p.init_depth for p in p0] == [2] * 4 + [3] * 4 + [4] * 4
    assert [p.key for p in p0] == [Key(0, i) for i in range(12)]
    assert all(p.origin == "init" and p.parents == () and p.donor is None for p in p0)
    # Each slot has its own stream: slot 5 is the depth-3 tree of stream (7, 0, 5).
    assert p0[5].body == random_tree(3, rng_for(7, 0, 5, Purpose.INIT_BODY))


def test_initial_population_is_a_function_of_the_seed(p0):
    assert [p.body for p in initial_plans(7, (2, 3, 4), 4)] == [p.body for p in p0]
    assert [p.body for p in initial_plans(8, (2, 3, 4), 4)] != [p.body for p in p0]


def test_offspring_slots_origins_and_streams(p0):
    pop, bodies = _population(p0)
    plans = make_offspring(3, pop, bodies, 7, n_mutation=5, n_crossover=2, tournament_size=3)
    assert [p.key for p in plans] == [Key(3, s) for s in range(7)]
    assert [p.origin for p in plans] == ["mutation"] * 5 + ["crossover"] * 2
    # The 5 + 2 x 2 tournaments of the generation's stream, in order: mutation parents, then
    # the crossover pairs A, B.
    winners = tournaments(pop, 9, 3, rng_for(7, 3, 0, Purpose.SELECTION))
    assert [link.parent for p in plans for link in p.parents] == [w.key for w in winners]
    for p in plans[:5]:
        (link,) = p.parents
        assert link.role == "mutation" and link.donor and p.donor == link.parent
        expected = mutate(bodies[link.parent], rng_for(7, 3, p.key.slot, Purpose.MUTATION))
        assert p.body == expected
        assert link.tree_edit_distance == tree_edit_distance(bodies[link.parent], p.body)
    for p in plans[5:]:
        a, b = p.parents
        assert (a.role, b.role) == ("crossover_a", "crossover_b")
        assert a.donor != b.donor
        rng = rng_for(7, 3, p.key.slot, Purpose.CROSSOVER)
        assert p.body == crossover(bodies[a.parent], bodies[b.parent], rng)
        # The donor is the parent nearer the child in tree edit distance, A on a tie.
        d_a = tree_edit_distance(p.body, bodies[a.parent])
        d_b = tree_edit_distance(p.body, bodies[b.parent])
        assert (a.tree_edit_distance, b.tree_edit_distance) == (d_a, d_b)
        assert p.donor == (a.parent if d_a <= d_b else b.parent)


def test_offspring_are_reproducible_and_leave_the_parents_alone(p0):
    pop, bodies = _population(p0)
    before = {k: b.to_json() for k, b in bodies.items()}
    one = make_offspring(1, pop, bodies, 7, 5, 1, 3)
    two = make_offspring(1, list(pop), dict(bodies), 7, 5, 1, 3)
    assert [p.body for p in one] == [p.body for p in two]
    assert [p.parents for p in one] == [p.parents for p in two]
    assert {k: b.to_json() for k, b in bodies.items()} == before


def test_parents_are_tournament_winners(p0):
    pop, bodies = _population(p0)
    worst = pop[0]
    # Make one member strictly the worst: it can never win a tournament of 3 distinct members.
    pop = [Contestant(c.key, -5.0 if c.key == worst.key else c.fitness) for c in pop]
    parents = set()
    for g in range(1, 6):
        for p in make_offspring(g, pop, bodies, 7, 5, 1, 3):
            parents.update(link.parent for link in p.parents)
    assert worst.key not in parents
    assert parents <= set(bodies)


def test_offspring_need_a_generation_of_one_or_more(p0):
    pop, bodies = _population(p0)
    with pytest.raises(ValueError):
        make_offspring(0, pop, bodies, 7, 5, 1, 3)


def test_descriptor_distance_is_recorded(p0):
    pop, bodies = _population(p0)
    plans = make_offspring(2, pop, bodies, 7, 5, 1, 3)
    for p in plans:
        child = descriptors(p.body).as_array()
        for link in p.parents:
            parent = descriptors(bodies[link.parent]).as_array()
            assert link.descriptor_distance == pytest.approx(np.sqrt(((child - parent) ** 2).sum()))
    assert any(link.descriptor_distance > 0 for p in plans for link in p.parents)
