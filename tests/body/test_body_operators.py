"""Limits, random bodies, mutation and crossover (SPEC §1.2, §1.4, §1.5)."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from conftest import penetrating_pairs, raw_tree
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.body import (
    MAX_HINGES,
    MAX_PARTS,
    Body,
    Face,
    ModuleType,
    Node,
    apply_limits,
    crossover,
    enforce_part_limits,
    example,
    mutate,
    random_tree,
    repair_collisions,
)
from lamarckctl.body import operators as ops
from lamarckctl.errors import ConfigError

B, H, C = ModuleType.BRICK, ModuleType.HINGE, ModuleType.CORE
seeds = st.integers(0, 2**32 - 1)
depths = st.integers(1, 5)


def rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(seed)


def assert_valid(body: Body) -> None:
    """A valid tree within the limits, with no penetrating pair, that round-trips via JSON."""
    assert body.root.type is C
    assert body.n_modules <= MAX_PARTS
    assert body.n_hinges <= MAX_HINGES
    assert Body.from_json(body.to_json()) == body
    assert Body.from_json(body.to_json()).to_json() == body.to_json()
    assert apply_limits(body) == body
    assert penetrating_pairs(body) == []


def levels(body: Body) -> int:
    return 1 + max(len(p) for p in body.paths())


# -- limits ------------------------------------------------------------------------------------
def hinge_star(n_per_leg: int) -> Body:
    def leg(n: int) -> Node:
        return Node(H, 0, ((Face.FRONT, leg(n - 1)),)) if n > 1 else Node(H)

    legs = tuple((f, leg(n_per_leg)) for f in (Face.FRONT, Face.BACK, Face.LEFT, Face.RIGHT))
    return Body(Node(C, 0, legs))


def test_hinge_cap_keeps_the_first_twelve_in_bfs_order():
    body = hinge_star(4)  # 16 hinges in four straight legs, collision-free
    capped = apply_limits(body)
    assert capped.n_hinges == MAX_HINGES
    # BFS fills level by level: levels 2-4 (3 x 4 = 12 hinges) survive, level 5 goes.
    assert max(len(p) for p in capped.paths()) == 3
    assert capped.paths() == body.paths()[:13]


def test_a_dropped_hinge_does_not_stop_later_siblings():
    right = Node(B, 0, ((Face.FRONT, Node(B)),))
    kids = ((Face.FRONT, Node(H)), (Face.BACK, Node(H)), (Face.LEFT, Node(H)), (Face.RIGHT, right))
    capped = enforce_part_limits(Body(Node(C, 0, kids)), max_hinges=2)
    # The LEFT hinge would be the third: it goes; the RIGHT brick after it stays, with its child.
    assert capped.paths() == [
        (),
        (Face.FRONT,),
        (Face.BACK,),
        (Face.RIGHT,),
        (Face.RIGHT, Face.FRONT),
    ]


def test_part_cap_counts_the_core_and_drops_whole_subtrees():
    capped = enforce_part_limits(hinge_star(3), max_parts=6)
    assert capped.n_modules == 6
    assert capped.paths() == hinge_star(3).paths()[:6]


def test_collision_repair_runs_before_the_part_cap():
    # Big unlimited trees: parts removed by the repair must not use up the 25 places.
    wrong_order_differs = False
    for seed in range(12):
        body = raw_tree(seed, 5)
        limited = apply_limits(body)
        assert limited == enforce_part_limits(repair_collisions(body))
        if repair_collisions(body).n_modules >= MAX_PARTS:
            assert limited.n_modules == MAX_PARTS or limited.n_hinges == MAX_HINGES
        wrong_order_differs |= repair_collisions(enforce_part_limits(body)) != limited
    assert wrong_order_differs  # the order is observable on these trees


def test_examples_are_within_the_limits():
    for name, hinges in (("gecko", 6), ("spider", 8), ("snake", 8)):
        body = example(name)
        assert body.n_hinges == hinges
        assert body.viable
        assert_valid(body)


# -- random trees ------------------------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(seed=seeds, depth=depths)
def test_random_trees_are_valid_and_no_deeper_than_asked(seed, depth):
    body = random_tree(depth, rng(seed))
    assert_valid(body)
    assert levels(body) <= depth


def test_random_tree_is_deterministic_for_a_seed():
    assert random_tree(4, rng(11)) == random_tree(4, rng(11))
    assert len({random_tree(4, rng(s)).hash for s in range(20)}) > 15


def test_depth_one_is_the_core_alone_and_bad_depths_are_refused():
    assert random_tree(1, rng(0)) == Body.core_only()
    with pytest.raises(ConfigError, match="depth"):
        random_tree(0, rng(0))


def test_each_face_draws_brick_hinge_or_none_uniformly():
    counts: Counter = Counter()
    rotations: Counter = Counter()
    for s in range(600):
        body = random_tree(2, rng(s))
        for face in (Face.FRONT, Face.BACK, Face.LEFT, Face.RIGHT):
            child = body.root.child(face)
            counts[child.type if child else None] += 1
            if child:
                rotations[child.rotation] += 1
    # 2400 draws: about 800 each (depth-2 children never collide with the core).
    assert all(700 < counts[k] < 900 for k in (B, H, None)), counts
    assert sorted(rotations) == [0, 45, 90, 135, 180, 225, 270, 315]
    assert all(150 < v < 250 for v in rotations.values()), rotations


# -- mutation ----------------------------------------------------------------------------------
def labelled_nodes(body: Body) -> set[tuple]:
    return {(p, n.type, n.rotation) for p, n in body.bfs()}


@settings(max_examples=40, deadline=None)
@given(seed=seeds, depth=depths, mseed=seeds)
def test_mutation_is_valid_leaves_its_input_and_changes_one_branch(seed, depth, mseed):
    parent = random_tree(depth, rng(seed))
    before = parent.to_json()
    child = mutate(parent, rng(mseed))
    assert parent.to_json() == before
    assert_valid(child)
    if parent.n_modules == 1:
        assert levels(child) <= 2
        return
    new = labelled_nodes(child) - labelled_nodes(parent)
    # Everything new hangs at or just below one module place of the parent (the replaced one):
    # a module and at most one leaf on each of its faces (a brick has five).
    assert len(new) <= 6
    assert any(
        all(p[: len(t)] == t and len(p) <= len(t) + 1 for p, _, _ in new)
        for t in parent.paths()
        if t
    ), new


def test_mutation_is_deterministic_and_usually_changes_the_body():
    body = example("spider")
    assert mutate(body, rng(3)) == mutate(body, rng(3))
    changed = sum(mutate(body, rng(s)) != body for s in range(30))
    assert changed >= 15


def test_mutating_the_core_alone_grows_a_depth_two_tree():
    grown = {mutate(Body.core_only(), rng(s)).n_modules for s in range(20)}
    assert max(grown) > 1
    assert max(grown) <= 5


# -- crossover ---------------------------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(sa=seeds, sb=seeds, sx=seeds, da=depths, db=depths)
def test_crossover_is_valid_and_leaves_both_parents(sa, sb, sx, da, db):
    a, b = random_tree(da, rng(sa)), random_tree(db, rng(sb))
    ja, jb = a.to_json(), b.to_json()
    child = crossover(a, b, rng(sx))
    assert (a.to_json(), b.to_json()) == (ja, jb)
    assert_valid(child)


def test_crossover_puts_one_of_bs_branches_in_place_of_one_of_as(monkeypatch):
    monkeypatch.setattr(ops, "mutate", lambda body, _rng: body)  # look before the mutation
    a, b = example("spider"), example("snake")
    candidates = {
        apply_limits(a.replace(p, b.get(q))) for p in a.paths() if p for q in b.paths() if q
    }
    for s in range(10):
        assert crossover(a, b, rng(s)) in candidates
    assert len({crossover(a, b, rng(s)) for s in range(10)}) > 3


def test_crossover_mutates_its_child():
    a, b = example("spider"), example("gecko")
    plain = []

    def record(body, _rng):
        plain.append(body)
        return body

    child = crossover(a, b, rng(5))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(ops, "mutate", record)
        unmutated = crossover(a, b, rng(5))
    assert len(plain) == 1
    assert child == mutate(unmutated, _after_crossover_draws(a, b, 5))


def _after_crossover_draws(a: Body, b: Body, seed: int) -> np.random.Generator:
    # The generator state crossover hands to mutate: after its two branch draws.
    g = rng(seed)
    g.integers(a.n_modules - 1)
    g.integers(b.n_modules - 1)
    return g


def test_crossover_with_a_bare_core_parent_is_a_mutation_of_a():
    a = example("gecko")
    assert crossover(a, Body.core_only(), rng(2)) == mutate(a, rng(2))
