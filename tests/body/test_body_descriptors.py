"""The 8 morphological descriptors (SPEC §8), hand-computed on small and reference bodies."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.body import (
    DESCRIPTOR_NAMES,
    Body,
    Descriptors,
    Face,
    ModuleType,
    Node,
    crossover,
    descriptor_distance,
    descriptors,
    example,
    grid_cells,
    random_tree,
)

B, H, C = ModuleType.BRICK, ModuleType.HINGE, ModuleType.CORE
SIDES = (Face.FRONT, Face.BACK, Face.LEFT, Face.RIGHT)


def body(*kids: tuple[Face, Node]) -> Body:
    return Body(Node(C, 0, tuple(kids)))


def check(b: Body, **expected: float) -> None:
    got = descriptors(b).as_dict()
    assert list(got) == list(DESCRIPTOR_NAMES)
    assert got == pytest.approx(expected), got


def test_field_order_and_names():
    assert DESCRIPTOR_NAMES == (
        "branching",
        "limbs",
        "length_of_limbs",
        "coverage",
        "joints",
        "proportion",
        "symmetry",
        "size",
    )
    d = descriptors(example("gecko"))
    np.testing.assert_array_equal(d.as_array(), list(d.as_dict().values()))
    assert d.as_array().shape == (8,)
    assert Descriptors.from_array(d.as_array()) == d


def test_core_alone():
    # m = 1: every ratio with a zero denominator is 0; one cell covers its 1x1x1 box.
    check(
        Body.core_only(),
        branching=0,
        limbs=0,
        length_of_limbs=0,
        coverage=1,
        joints=0,
        proportion=1,
        symmetry=0,
        size=1 / 25,
    )


def test_core_with_four_bricks():
    # Full core (1 / floor(5/5)); 4 leaves of l_max(5) = 4; a plus sign in a 3x3 box.
    check(
        body(*((f, Node(B)) for f in SIDES)),
        branching=1,
        limbs=1,
        length_of_limbs=0,
        coverage=5 / 9,
        joints=0,
        proportion=1,
        symmetry=1,
        size=5 / 25,
    )


def test_hinge_then_brick_in_front():
    # m = 3: leaves 1 / l_max 2; the hinge has one child: 1 / (m - 2) and 1 / floor(2 / 2);
    # cells (0,0) (0,1) (0,2): a full 1x3 box; nothing off the plane x = 0 and no mirror in y.
    check(
        body((Face.FRONT, Node(H, 0, ((Face.FRONT, Node(B)),)))),
        branching=0,
        limbs=0.5,
        length_of_limbs=1,
        coverage=1,
        joints=1,
        proportion=1 / 3,
        symmetry=0,
        size=3 / 25,
    )


def test_coinciding_cells_count_once_and_keep_the_first_module_in_bfs_order():
    # BACK brick with a LEFT hinge and a RIGHT brick; RIGHT brick with a RIGHT brick.
    # Cells: core (0,0); (0,-1) brick; (1,0) brick; BACK's LEFT -> (1,-1) hinge;
    # BACK's RIGHT -> (-1,-1) brick; RIGHT's RIGHT turns to -y -> (1,-1) again (a brick).
    b = body(
        (Face.BACK, Node(B, 0, ((Face.LEFT, Node(H)), (Face.RIGHT, Node(B))))),
        (Face.RIGHT, Node(B, 0, ((Face.RIGHT, Node(B)),))),
    )
    cells = grid_cells(b)
    assert cells[(Face.BACK, Face.LEFT)] == cells[(Face.RIGHT, Face.RIGHT)] == (1, -1, 0)
    # m = 6: leaves 3 / l_max(6) = 4; one-child: RIGHT brick, 1 / 4; 5 cells in a 3x2 box;
    # symmetry about x = 0: (1,-1) keeps the hinge, whose mirror (-1,-1) is a brick: 0 of 3.
    check(
        b,
        branching=0,
        limbs=0.75,
        length_of_limbs=0.25,
        coverage=5 / 6,
        joints=0,
        proportion=2 / 3,
        symmetry=0,
        size=6 / 25,
    )


@pytest.mark.parametrize(
    ("rotation", "cell"),
    [
        (0, (-1, 1, 0)),
        (45, (-1, 1, 0)),
        (90, (0, 1, 1)),
        (135, (0, 1, 1)),
        (180, (1, 1, 0)),
        (315, (0, 1, -1)),
    ],
)
def test_rotations_are_rounded_down_to_right_angles_for_the_grid(rotation, cell):
    b = body((Face.FRONT, Node(B, rotation, ((Face.LEFT, Node(B)),))))
    assert grid_cells(b)[(Face.FRONT, Face.LEFT)] == cell


def test_symmetry_takes_the_better_plane_and_needs_matching_types():
    # Bricks LEFT and RIGHT: mirror images about x = 0 (2 of 2); a FRONT hinge lies on it.
    sym = body((Face.FRONT, Node(H)), (Face.LEFT, Node(B)), (Face.RIGHT, Node(B)))
    assert descriptors(sym).symmetry == 1.0
    mixed = body((Face.LEFT, Node(B)), (Face.RIGHT, Node(H)))
    assert descriptors(mixed).symmetry == 0.0
    # About y = 0 the FRONT and BACK bricks match (2 of 2; LEFT lies on that plane), about
    # x = 0 the LEFT brick has no mirror (0 of 1): the better plane counts.
    fb = body((Face.FRONT, Node(B)), (Face.BACK, Node(B)), (Face.LEFT, Node(B)))
    assert descriptors(fb).symmetry == 1.0
    # A hinge left of the FRONT brick, cell (-1, 1), has no mirror about either plane.
    fb = fb.replace((Face.FRONT, Face.LEFT), Node(H))
    assert descriptors(fb).symmetry == pytest.approx(2 / 3)


def test_gecko():
    # 13 modules in 13 cells of a 5x5 box; the 4 feet are the leaves (l_max(13) = 10);
    # the 6 hinges and the first spine brick have one child (7 / 11); no full module.
    check(
        example("gecko"),
        branching=0,
        limbs=0.4,
        length_of_limbs=7 / 11,
        coverage=13 / 25,
        joints=1,
        proportion=1,
        symmetry=1,
        size=13 / 25,
    )


def test_spider():
    # A plus sign of four 4-cell legs in a 9x9 box; the full core is the one branching module
    # (floor(17 / 5) = 3); 4 feet of l_max(17) = 13; 12 one-child modules of 15.
    check(
        example("spider"),
        branching=1 / 3,
        limbs=4 / 13,
        length_of_limbs=12 / 15,
        coverage=17 / 81,
        joints=1,
        proportion=1,
        symmetry=1,
        size=17 / 25,
    )


def test_snake():
    # A straight 1x9 line; one leaf of l_max(9) = 7; 7 active hinges exceed floor(8 / 2) = 4,
    # so joints is capped at 1.
    check(
        example("snake"),
        branching=0,
        limbs=1 / 7,
        length_of_limbs=1,
        coverage=1,
        joints=1,
        proportion=1 / 9,
        symmetry=0,
        size=9 / 25,
    )


def test_descriptor_distance_is_euclidean():
    a, b = descriptors(example("gecko")), descriptors(example("snake"))
    assert descriptor_distance(a, b) == pytest.approx(np.linalg.norm(a.as_array() - b.as_array()))
    assert descriptor_distance(a, a) == 0.0
    assert descriptor_distance(a, b) == descriptor_distance(b, a)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), depth=st.integers(1, 6))
def test_every_descriptor_is_in_the_unit_interval(seed, depth):
    rng = np.random.default_rng(seed)
    a = random_tree(depth, rng)
    for b in (a, crossover(a, random_tree(depth, rng), rng)):
        values = descriptors(b).as_array()
        assert np.all(values >= 0) and np.all(values <= 1), (b.to_json(), values)
