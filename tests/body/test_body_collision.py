"""Collision repair (SPEC §1.3): penetration only, BFS order, subtrees dropped with their root."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import penetrating_pairs, raw_tree, sat_overlap
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.body import (
    Body,
    BoxPose,
    Face,
    ModuleType,
    Node,
    find_collisions,
    penetration_depth,
    repair_collisions,
)
from lamarckctl.body.modules import rot_y, rot_z

B, H, C = ModuleType.BRICK, ModuleType.HINGE, ModuleType.CORE
HALF = np.array([0.05, 0.05, 0.05])


def brick_at(x: float, y: float = 0.0, rot: np.ndarray | None = None) -> BoxPose:
    rot = np.eye(3) if rot is None else rot
    return BoxPose((), B, "box", HALF, np.array([x, y, 0.0]), rot)


def test_two_bricks_overlapping_by_one_centimetre_penetrate_by_one_centimetre():
    assert penetration_depth(brick_at(0), brick_at(0.09)) == pytest.approx(0.01, abs=1e-9)


def test_two_bricks_exactly_touching_do_not_penetrate():
    assert penetration_depth(brick_at(0), brick_at(0.10)) <= 1e-12
    # Touching with a sideways offset (face against part of a face) is still touching.
    assert penetration_depth(brick_at(0), brick_at(0.10, 0.03)) <= 1e-12


def test_separated_bricks_do_not_penetrate():
    assert penetration_depth(brick_at(0), brick_at(0.2)) == 0.0


def test_rotated_brick_depth_matches_the_separating_axis_value():
    a, b = brick_at(0), brick_at(0.11, rot=rot_z(45) @ rot_y(30))
    assert penetration_depth(a, b) == pytest.approx(sat_overlap(a, b), abs=1e-9)
    assert penetration_depth(a, b) > 0.01


def chain_into_core() -> Body:
    # FRONT brick, its RIGHT brick, whose RIGHT brick turns back into the core by 5 cm.
    third = Node(B, 0)
    second = Node(B, 0, ((Face.FRONT, Node(B)), (Face.RIGHT, third)))
    return Body(Node(C, 0, ((Face.FRONT, Node(B, 0, ((Face.RIGHT, second),))),)))


def test_a_part_that_bends_back_into_the_core_is_dropped_and_its_sibling_kept():
    body = chain_into_core()
    hits = find_collisions(body)
    assert [(a, b) for a, b, _ in hits] == [((), (Face.FRONT, Face.RIGHT, Face.RIGHT))]
    assert hits[0][2] == pytest.approx(0.05, abs=1e-9)
    repaired = repair_collisions(body)
    paths = set(repaired.paths())
    assert (Face.FRONT, Face.RIGHT, Face.RIGHT) not in paths
    # Only the colliding child goes: its sibling on the FRONT face stays.
    assert (Face.FRONT, Face.RIGHT, Face.FRONT) in paths
    assert repaired.n_modules == body.n_modules - 1
    assert find_collisions(repaired) == []


def test_the_whole_subtree_of_a_colliding_child_goes():
    body = chain_into_core()
    deep = body.replace((Face.FRONT, Face.RIGHT, Face.RIGHT), Node(B, 0, ((Face.FRONT, Node(H)),)))
    assert repair_collisions(deep) == repair_collisions(body)


def test_touching_faces_of_non_adjacent_modules_are_kept():
    # A brick on top of the core's LEFT brick touches the core's left face all along one side.
    body = Body(Node(C, 0, ((Face.LEFT, Node(B, 0, ((Face.TOP, Node(B)),))),)))
    assert repair_collisions(body) == body
    assert find_collisions(body) == []


def test_stator_and_rotor_of_one_hinge_and_parent_child_contacts_never_count():
    # A hinge chain: every box touches its neighbours; none of that is a collision.
    chain = Node(H, 0, ((Face.FRONT, Node(H, 90, ((Face.FRONT, Node(B, 45)),))),))
    body = Body(Node(C, 0, ((Face.FRONT, chain),)))
    assert repair_collisions(body) == body


def test_the_first_in_bfs_order_wins_a_contested_place():
    # Two branches compete for the same space left of the core's FRONT brick: the core's LEFT
    # brick's RIGHT child (level 2) and the FRONT brick's LEFT child (level 2, earlier face).
    left = Node(B, 0, ((Face.RIGHT, Node(B)),))
    front = Node(B, 0, ((Face.LEFT, Node(B)),))
    body = Body(Node(C, 0, ((Face.FRONT, front), (Face.LEFT, left))))
    repaired = repair_collisions(body)
    assert (Face.FRONT, Face.LEFT) in repaired.paths()
    assert (Face.LEFT, Face.RIGHT) not in repaired.paths()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), depth=st.integers(2, 4))
def test_repair_leaves_no_penetration_and_drops_only_parts_that_penetrate(seed, depth):
    body = raw_tree(seed, depth)
    before = body.to_json()
    repaired = repair_collisions(body)
    assert body.to_json() == before
    assert penetrating_pairs(repaired) == []
    assert repair_collisions(repaired) == repaired
    kept = set(repaired.paths())
    assert kept <= set(body.paths())
    # Minimality: every dropped child whose parent was kept penetrates the repaired body when
    # put back alone (the repaired body contains everything it was tested against).
    for path in body.paths():
        if path and path not in kept and path[:-1] in kept:
            node = body.get(path)
            alone = repaired.replace(path, Node(node.type, node.rotation))
            assert any(path in (a, b) for a, b, _ in penetrating_pairs(alone)), path


def test_find_collisions_agrees_with_the_separating_axis_check():
    for seed in range(4):
        body = raw_tree(seed, 4)
        ours = {(a, b) for a, b, _ in find_collisions(body)}
        theirs = {(a, b) for a, b, _ in penetrating_pairs(body)}
        assert ours == theirs
