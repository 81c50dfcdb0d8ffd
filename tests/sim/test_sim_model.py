"""Body → MuJoCo: names, physics options, masses, kinematics, stepping and MJCF export."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lamarckctl.body.examples import EXAMPLE_NAMES, example
from lamarckctl.body.kinematics import box_poses, lowest_z
from lamarckctl.body.modules import Face, ModuleType
from lamarckctl.body.operators import random_tree
from lamarckctl.body.tree import Body, Node, path_name
from lamarckctl.sim.model import build_model, mjcf_xml

F, T = Face, ModuleType


def _leg(rotation: int = 90) -> Node:
    return Node(T.HINGE, rotation, ((F.FRONT, Node(T.BRICK, 45)),))


#: A hand-made body with every module type, rotations off the right angles and a brick TOP face.
MIXED = Body(
    Node(
        T.CORE,
        0,
        (
            (F.FRONT, _leg(90)),
            (F.LEFT, Node(T.HINGE, 0, ((F.FRONT, Node(T.HINGE, 135)),))),
            (F.RIGHT, Node(T.BRICK, 0, ((F.FRONT, _leg(270)), (F.TOP, Node(T.HINGE, 45))))),
        ),
    )
)


def _bodies() -> list[Body]:
    return [MIXED] + [example(n) for n in EXAMPLE_NAMES]


def _assert_matches_kinematics(body: Body) -> None:
    cb = build_model(body)
    d = mujoco.MjData(cb.model)
    mujoco.mj_forward(cb.model, d)
    poses = box_poses(body)
    assert len(poses) == len(cb.box_geoms)
    for (path, part, gid), pose in zip(cb.box_geoms, poses, strict=True):
        assert (path, part) == (pose.path, pose.part)
        np.testing.assert_allclose(d.geom_xpos[gid], pose.center + cb.spawn_offset, atol=1e-9)
        np.testing.assert_allclose(d.geom_xmat[gid].reshape(3, 3), pose.rot, atol=1e-9)
        np.testing.assert_allclose(cb.model.geom_size[gid], pose.half, atol=0)


@pytest.mark.parametrize("body", _bodies(), ids=["mixed", *EXAMPLE_NAMES])
def test_box_world_poses_equal_forward_kinematics(body: Body) -> None:
    _assert_matches_kinematics(body)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), depth=st.integers(1, 5))
def test_random_bodies_compile_and_match_kinematics(seed: int, depth: int) -> None:
    _assert_matches_kinematics(random_tree(depth, np.random.default_rng(seed)))


@pytest.mark.parametrize("body", _bodies(), ids=["mixed", *EXAMPLE_NAMES])
def test_spawn_puts_the_lowest_point_one_centimetre_up(body: Body) -> None:
    cb = build_model(body)
    d = mujoco.MjData(cb.model)
    mujoco.mj_forward(cb.model, d)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    zmin = min(
        float(((corners * cb.model.geom_size[g]) @ d.geom_xmat[g].reshape(3, 3).T)[:, 2].min())
        + d.geom_xpos[g][2]
        for _, _, g in cb.box_geoms
    )
    assert zmin == pytest.approx(0.01, abs=1e-12)
    assert cb.spawn_height_m == pytest.approx(0.01 - lowest_z(body), abs=1e-15)
    assert np.array_equal(d.xquat[cb.core_body_id], [1.0, 0.0, 0.0, 0.0])


def test_every_element_is_named_after_its_tree_path() -> None:
    cb = build_model(MIXED)
    m = cb.model
    for path, node in MIXED.bfs():
        name = path_name(path)
        assert m.body(name).id >= 0
        if node.type is T.HINGE:
            assert m.body(f"{name}_rotor").id >= 0
            assert m.joint(name).type == mujoco.mjtJoint.mjJNT_HINGE
            assert m.actuator(name).trnid[0] == m.joint(name).id
            for part in ("stator", "rotor"):
                assert m.sensor(f"{name}_{part}_floor").type == mujoco.mjtSensor.mjSENS_CONTACT
    hinge_names = [path_name(p) for p in MIXED.hinge_paths()]
    assert [m.actuator(i).name for i in cb.actuator_ids] == hinge_names
    assert [m.joint(i).name for i in range(1, m.njnt)] == hinge_names


def test_physics_options_servo_and_joints_follow_the_spec() -> None:
    cb = build_model(MIXED)
    m = cb.model
    assert m.opt.timestep == 0.002
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.gravity[2] == pytest.approx(-9.81)
    assert m.geom("floor").friction[0] == 1.0
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE and m.jnt_bodyid[0] == cb.core_body_id
    hinges = np.arange(1, m.njnt)
    assert not m.jnt_limited[hinges].any()
    assert np.all(m.dof_damping[cb.hinge_qvel_adr] == 0)
    assert np.all(m.dof_armature[cb.hinge_qvel_adr] == 0)
    np.testing.assert_array_equal(m.jnt_axis[hinges], np.tile([0.0, 0.0, 1.0], (len(hinges), 1)))
    np.testing.assert_array_equal(m.jnt_pos[hinges], np.tile([0.0, 0.06, 0.0], (len(hinges), 1)))
    for a in cb.actuator_ids:
        assert m.actuator_gainprm[a, 0] == 1.0  # kp
        np.testing.assert_array_equal(m.actuator_biasprm[a, :3], [0.0, -1.0, -1.0])  # -kp, -kv
        np.testing.assert_allclose(m.actuator_ctrlrange[a], [-math.pi / 2, math.pi / 2])
        assert m.actuator_ctrllimited[a] and not m.actuator_forcelimited[a]


def test_servo_torque_is_kp_error_minus_kv_velocity() -> None:
    cb = build_model(MIXED)
    m, d = cb.model, mujoco.MjData(cb.model)
    j, a = cb.hinge_qpos_adr[0], cb.actuator_ids[0]
    d.qpos[j], d.qvel[cb.hinge_qvel_adr[0]], d.ctrl[a] = 0.3, 0.7, 1.0
    mujoco.mj_forward(m, d)
    assert d.actuator_force[a] == pytest.approx(1.0 * (1.0 - 0.3) - 1.0 * 0.7, abs=1e-12)


def test_masses_of_modules() -> None:
    body = MIXED
    cb = build_model(body)
    kinds = [node.type for _, node in body.bfs()]
    assert (kinds.count(T.BRICK), kinds.count(T.HINGE)) == (3, 5)
    assert cb.model.body_subtreemass[cb.core_body_id] == pytest.approx(
        1.0 + 0.055 * 3 + 0.12 * 5, abs=1e-12
    )
    stator = cb.model.body(path_name((F.LEFT,)))
    rotor = cb.model.body(path_name((F.LEFT,)) + "_rotor")
    assert stator.mass[0] == pytest.approx(0.08) and rotor.mass[0] == pytest.approx(0.04)
    # The 0.06 kg point mass sits at the attachment point and never collides.
    mass_geom = cb.model.geom(path_name((F.LEFT,)) + "_mass")
    assert mass_geom.contype[0] == 0 and mass_geom.conaffinity[0] == 0
    np.testing.assert_array_equal(mass_geom.pos, [0.0, 0.0, 0.0])


def test_stator_and_rotor_of_a_hinge_never_collide() -> None:
    cb = build_model(MIXED)
    m = cb.model
    pairs = {
        (int(m.exclude_signature[i]) >> 16, int(m.exclude_signature[i]) & 0xFFFF)
        for i in range(m.nexclude)
    }
    for path in MIXED.hinge_paths():
        s, r = m.body(path_name(path)).id, m.body(path_name(path) + "_rotor").id
        assert (s, r) in pairs or (r, s) in pairs


@pytest.mark.parametrize("body", _bodies(), ids=["mixed", *EXAMPLE_NAMES])
def test_2000_steps_under_random_controls_stay_finite(body: Body) -> None:
    cb = build_model(body)
    m, d = cb.model, mujoco.MjData(cb.model)
    rng = np.random.default_rng(0)
    for _ in range(20):
        d.ctrl[:] = rng.uniform(-math.pi / 2, math.pi / 2, size=m.nu)
        mujoco.mj_step(m, d, 100)
    assert np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
    assert not d.warning.number.any()
    assert d.time == pytest.approx(4.0)


def test_mjcf_loads_from_a_file_and_steps(tmp_path) -> None:
    body = example("gecko")
    path = tmp_path / "robot.xml"
    path.write_text(mjcf_xml(body))
    m = mujoco.MjModel.from_xml_path(str(path))
    built = build_model(body).model
    assert (m.nbody, m.ngeom, m.njnt, m.nu, m.nsensor) == (
        built.nbody,
        built.ngeom,
        built.njnt,
        built.nu,
        built.nsensor,
    )
    d = mujoco.MjData(m)
    d.ctrl[:] = 0.5
    mujoco.mj_step(m, d, 200)
    assert np.isfinite(d.qpos).all()
    np.testing.assert_allclose(m.body_mass, built.body_mass, atol=1e-9)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), depth=st.integers(2, 5))
def test_random_bodies_step_2000_times_under_random_controls(seed: int, depth: int) -> None:
    body = random_tree(depth, np.random.default_rng(seed))
    cb = build_model(body)
    m, d = cb.model, mujoco.MjData(cb.model)
    rng = np.random.default_rng(seed)
    for _ in range(20):
        d.ctrl[:] = rng.uniform(-math.pi / 2, math.pi / 2, size=m.nu)
        mujoco.mj_step(m, d, 100)
    assert np.isfinite(d.qpos).all() and not d.warning.number.any()
