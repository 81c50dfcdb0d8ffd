"""Tree edit distance (SPEC §1.6): unit-cost Zhang–Shasha on (face, type, rotation) labels."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.body import Body, Face, ModuleType, Node, example, mutate, random_tree
from lamarckctl.body import tree_edit_distance as ted

B, H, C = ModuleType.BRICK, ModuleType.HINGE, ModuleType.CORE


def body(*kids: tuple[Face, Node]) -> Body:
    return Body(Node(C, 0, tuple(kids)))


CORE = Body.core_only()
FB = body((Face.FRONT, Node(B)))


@pytest.mark.parametrize(
    ("a", "b", "expected"),
    [
        (CORE, CORE, 0),
        (CORE, FB, 1),  # insert one node
        (FB, body((Face.FRONT, Node(B, 90))), 1),  # rotation differs: relabel
        (FB, body((Face.BACK, Node(B))), 1),  # face differs: relabel
        (FB, body((Face.FRONT, Node(H))), 1),  # type differs: relabel
        (FB, body((Face.FRONT, Node(B)), (Face.LEFT, Node(H))), 1),
        (CORE, body((Face.FRONT, Node(B, 0, ((Face.FRONT, Node(H)),)))), 2),
        # Deleting the middle brick lifts its child; the child's label (FRONT, hinge, 0) then
        # matches: one edit, not two.
        (body((Face.FRONT, Node(B, 0, ((Face.FRONT, Node(H)),)))), body((Face.FRONT, Node(H))), 1),
        (
            body((Face.FRONT, Node(B)), (Face.BACK, Node(B))),
            body((Face.LEFT, Node(H, 45)), (Face.RIGHT, Node(H, 45))),
            2,
        ),
    ],
)
def test_hand_checked_pairs(a, b, expected):
    assert ted(a, b) == expected
    assert ted(b, a) == expected
    assert isinstance(ted(a, b), int)


def test_examples_distances_are_bounded_by_their_sizes():
    names = ("gecko", "spider", "snake")
    for x in names:
        assert ted(example(x), example(x)) == 0
        for y in names:
            d = ted(example(x), example(y))
            # Relabel the shared root, delete the rest of one and insert the rest of the other.
            assert d <= example(x).n_modules + example(y).n_modules - 2
            assert (d == 0) == (x == y)
    # Spider to snake: the snake is one chain, so at most one spider leg (hinge 0, brick,
    # hinge 90, brick) maps onto 4 of its hinges, two of them relabelled (brick -> hinge 90);
    # the other 12 spider modules are deleted and 4 more snake hinges inserted: 2 + 12 + 4.
    assert ted(example("spider"), example("snake")) == 18


@settings(max_examples=30, deadline=None)
@given(sa=st.integers(0, 2**32 - 1), sb=st.integers(0, 2**32 - 1), sc=st.integers(0, 2**32 - 1))
def test_distance_is_a_metric_on_random_bodies(sa, sb, sc):
    a = random_tree(4, np.random.default_rng(sa))
    b = random_tree(3, np.random.default_rng(sb))
    c = mutate(a, np.random.default_rng(sc))
    assert ted(a, a) == 0
    assert ted(a, b) == ted(b, a)
    assert (ted(a, b) == 0) == (a == b)
    assert ted(a, b) <= ted(a, c) + ted(c, b)
    assert abs(a.n_modules - b.n_modules) <= ted(a, b) <= a.n_modules + b.n_modules - 1
