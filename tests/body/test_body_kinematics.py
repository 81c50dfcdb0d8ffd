"""Forward kinematics against the tables of SPEC §1.1."""

from __future__ import annotations

import numpy as np
import pytest

from lamarckctl.body import Body, Face, ModuleType, Node, box_poses, lowest_z, module_frames

B, H = ModuleType.BRICK, ModuleType.HINGE


def one_child(face: Face, mtype: ModuleType, rotation: int = 0) -> Body:
    return Body(Node(ModuleType.CORE, 0, ((face, Node(mtype, rotation)),)))


def boxes_by_path(body: Body) -> dict:
    return {(b.path, b.part): b for b in box_poses(body)}


def test_core_box_is_a_20cm_cube_centred_10cm_along_y():
    (core,) = box_poses(Body.core_only())
    np.testing.assert_allclose(core.center, [0, 0.10, 0])
    np.testing.assert_allclose(core.half, [0.10, 0.10, 0.10])
    assert lowest_z(Body.core_only()) == pytest.approx(-0.10)


@pytest.mark.parametrize(
    ("face", "centre"),
    [
        (Face.FRONT, (0.0, 0.25, -0.05)),
        (Face.BACK, (0.0, -0.05, -0.05)),
        (Face.LEFT, (-0.15, 0.10, -0.05)),
        (Face.RIGHT, (0.15, 0.10, -0.05)),
    ],
)
def test_brick_on_each_core_face_sits_outside_it_with_bottom_level_with_the_core(face, centre):
    body = one_child(face, B)
    brick = boxes_by_path(body)[((face,), "box")]
    np.testing.assert_allclose(brick.center, centre, atol=1e-12)
    # SPEC §1.1: side sites are 5 cm below the core's centre, so the bottoms are level.
    assert brick.center[2] - brick.half[2] == pytest.approx(-0.10)
    assert lowest_z(body) == pytest.approx(-0.10)


def test_child_frame_of_core_left_points_its_y_axis_to_minus_x():
    frame = module_frames(one_child(Face.LEFT, B))[(Face.LEFT,)]
    np.testing.assert_allclose(frame.pos, [-0.10, 0.10, -0.05])
    np.testing.assert_allclose(frame.rot @ [0, 1, 0], [-1, 0, 0], atol=1e-12)


@pytest.mark.parametrize(
    ("face", "normal"),
    [
        (Face.FRONT, (0, 1, 0)),
        (Face.LEFT, (-1, 0, 0)),
        (Face.RIGHT, (1, 0, 0)),
        (Face.TOP, (0, 0, 1)),
        (Face.BOTTOM, (0, 0, -1)),
    ],
)
def test_brick_faces_send_children_along_their_outward_normal(face, normal):
    body = Body(Node(ModuleType.CORE, 0, ((Face.FRONT, Node(B, 0, ((face, Node(B)),))),)))
    parent_centre = np.array([0.0, 0.25, -0.05])
    child = boxes_by_path(body)[((Face.FRONT, face), "box")]
    # Two 10 cm cubes face to face: centres 10 cm apart along the face normal.
    np.testing.assert_allclose(child.center - parent_centre, 0.10 * np.array(normal), atol=1e-12)


def test_hinge_boxes_and_its_child_follow_the_module_table():
    body = Body(Node(ModuleType.CORE, 0, ((Face.FRONT, Node(H, 0, ((Face.FRONT, Node(B)),))),)))
    boxes = boxes_by_path(body)
    stator = boxes[((Face.FRONT,), "stator")]
    rotor = boxes[((Face.FRONT,), "rotor")]
    brick = boxes[((Face.FRONT, Face.FRONT), "box")]
    np.testing.assert_allclose(stator.center, [0, 0.23, -0.05], atol=1e-12)
    np.testing.assert_allclose(rotor.center, [0, 0.28, -0.05], atol=1e-12)
    np.testing.assert_allclose(stator.half, [0.02475, 0.0297, 0.02475])
    np.testing.assert_allclose(rotor.half, [0.025, 0.02, 0.025])
    # The hinge is 0.10 m long: its child starts at y = 0.30.
    np.testing.assert_allclose(brick.center, [0, 0.35, -0.05], atol=1e-12)


def test_rotation_rolls_the_module_about_its_own_y_axis():
    frame = module_frames(one_child(Face.FRONT, H, 90))[(Face.FRONT,)]
    # The +y (attachment) axis is unchanged; the hinge axis (local z) becomes horizontal.
    np.testing.assert_allclose(frame.rot @ [0, 1, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(frame.rot @ [0, 0, 1], [1, 0, 0], atol=1e-12)
    upright = module_frames(one_child(Face.FRONT, H, 0))[(Face.FRONT,)]
    np.testing.assert_allclose(upright.rot @ [0, 0, 1], [0, 0, 1], atol=1e-12)


def test_rotations_compose_along_a_chain():
    chain = Node(H, 90, ((Face.FRONT, Node(H, 90)),))
    body = Body(Node(ModuleType.CORE, 0, ((Face.FRONT, chain),)))
    frame = module_frames(body)[(Face.FRONT, Face.FRONT)]
    # 90° + 90° about the same y axis: the second hinge's axis points down.
    np.testing.assert_allclose(frame.rot @ [0, 0, 1], [0, 0, -1], atol=1e-12)


def test_brick_bottom_face_lowers_the_lowest_point():
    body = Body(Node(ModuleType.CORE, 0, ((Face.LEFT, Node(B, 0, ((Face.BOTTOM, Node(B)),))),)))
    assert lowest_z(body) == pytest.approx(-0.20)
