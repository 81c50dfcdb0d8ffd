"""Build the MuJoCo model of a body with ``mujoco.MjSpec`` (SPEC §1.1, §2).

One MuJoCo body per rigid part: the core (with the free joint), each brick, and for each hinge a
*stator* body welded to its parent and a *rotor* body that turns about the hinge joint. Every
element is named after its module's tree path (:func:`lamarckctl.body.tree.path_name`):

============  =====================================================================
element       names (``P`` = the module's path name, e.g. ``core_F_L``)
============  =====================================================================
bodies        ``core``; brick ``P``; hinge ``P`` (stator) and ``P_rotor``
geoms         ``floor``; ``core_box``; brick ``P_box``; hinge ``P_stator``, ``P_rotor``,
              ``P_mass`` (0.06 kg point mass at the attachment point, never collides)
joints        ``core_free``; hinge ``P``
actuators     hinge ``P`` (position servo, in hinge BFS order)
sensors       hinge ``P_stator_floor``, ``P_rotor_floor`` (contact sensors, data = found)
excludes      hinge ``P`` (stator body vs rotor body)
============  =====================================================================

The model is compiled once; the ids the simulator needs are collected into a frozen
:class:`CompiledBody` then, so nothing is looked up by name while stepping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from lamarckctl.body.kinematics import lowest_z
from lamarckctl.body.modules import (
    HINGE_ATTACH_MASS_KG,
    HINGE_AXIS,
    HINGE_AXIS_POS,
    MODULE_BOXES,
    SITES,
    ModuleType,
    rot_y,
)
from lamarckctl.body.tree import Body, Path, path_name
from lamarckctl.errors import SimulationError

__all__ = [
    "CompiledBody",
    "build_spec",
    "build_model",
    "mjcf_xml",
    "CORE_CENTER",
    "SERVO_KP",
    "TIMESTEP_S",
]

#: Physics time step in seconds [ARIEL] (SPEC §2). Episode lengths are step counts, never times.
TIMESTEP_S = 0.002

#: Servo gains and control range (SPEC §1.1).
SERVO_KP = 1.0
SERVO_KV = 1.0
CTRL_LIMIT = math.pi / 2
#: Floor friction (sliding, torsional, rolling); only the sliding value is fixed by SPEC §2.
FLOOR_FRICTION = (1.0, 0.005, 0.0001)
#: Centre of the core's box in its module frame: the MuJoCo core body sits here, so the free
#: joint's position and velocity are those of the core's centre.
CORE_CENTER = np.array(MODULE_BOXES[ModuleType.CORE][0].center)
#: Radius of the invisible sphere carrying a hinge's attachment mass.
_MASS_RADIUS_M = 0.005
_RGBA = {
    "box": (0.35, 0.55, 0.85, 1.0),
    "stator": (0.85, 0.55, 0.25, 1.0),
    "rotor": (0.95, 0.75, 0.35, 1.0),
}


@dataclass(frozen=True, eq=False)
class CompiledBody:
    """A compiled model and the ids the episode engine reads, in hinge BFS order.

    Attributes:
        model: the compiled model (do not change it; build another).
        body: the body it was built from.
        hinge_paths: hinge paths in BFS order (controller inputs and outputs follow it).
        spawn_height_m: z₀, the core centre's height at spawn (SPEC §4.1).
        core_body_id: MuJoCo body id of the core.
        core_qpos_adr: address of the free joint in qpos (x, y, z, qw, qx, qy, qz).
        core_qvel_adr: address of the free joint in qvel (linear world, angular local).
        hinge_qpos_adr: qpos address of each hinge joint (h,).
        hinge_qvel_adr: qvel address of each hinge joint (h,).
        actuator_ids: actuator of each hinge (h,); also its index in ctrl.
        contact_sensor_adr: sensordata address of each hinge's stator and rotor floor-contact
            sensors (h, 2); a value > 0 means that part touches the floor.
        floor_geom_id: geom id of the floor.
        box_geoms: ``(path, part, geom id)`` of every box, in kinematics order.
    """

    model: mujoco.MjModel
    body: Body
    hinge_paths: tuple[Path, ...]
    spawn_height_m: float
    core_body_id: int
    core_qpos_adr: int
    core_qvel_adr: int
    hinge_qpos_adr: np.ndarray
    hinge_qvel_adr: np.ndarray
    actuator_ids: np.ndarray
    contact_sensor_adr: np.ndarray
    floor_geom_id: int
    box_geoms: tuple[tuple[Path, str, int], ...]

    @property
    def n_hinges(self) -> int:
        return len(self.hinge_paths)

    @property
    def spawn_offset(self) -> np.ndarray:
        """World position (3,) of the core's module frame at spawn (identity orientation)."""
        # The core's box centre is at z = 0 of its module frame, so the frame sits at z₀.
        return np.array([0.0, 0.0, self.spawn_height_m])


def _quat(rot: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rot, dtype=float).ravel())
    return q


def _add_box(
    parent: mujoco.MjsBody,
    name: str,
    part: str,
    half: tuple[float, float, float],
    center: np.ndarray | tuple[float, float, float],
    mass: float,
) -> None:
    g = parent.add_geom()
    g.name = name
    g.type = mujoco.mjtGeom.mjGEOM_BOX
    g.size = np.asarray(half, dtype=float)
    g.pos = np.asarray(center, dtype=float)
    g.mass = mass
    g.rgba = _RGBA[part]


def build_spec(body: Body, clearance_m: float = 0.01) -> mujoco.MjSpec:
    """The (uncompiled) spec of ``body`` in the flat world of SPEC §2.

    Args:
        body: the body to build (any number of hinges, even 0).
        clearance_m: height of the body's lowest point above the floor at spawn.

    Returns:
        A fresh :class:`mujoco.MjSpec`.
    """
    spec = mujoco.MjSpec()
    spec.modelname = "lamarckctl_" + body.hash[:12]
    spec.compiler.degree = False  # every angle below is in radians
    spec.option.timestep = TIMESTEP_S
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST

    world = spec.worldbody
    floor = world.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0.0, 0.0, 0.05]  # infinite plane; 0.05 m is only the rendered grid spacing
    floor.friction = FLOOR_FRICTION
    floor.rgba = (0.8, 0.8, 0.8, 1.0)
    light = world.add_light()
    light.name = "sun"
    light.pos = [0.0, 0.0, 4.0]
    light.dir = [0.0, 0.0, -1.0]

    z0 = clearance_m - lowest_z(body)
    core = world.add_body()
    core.name = "core"
    core.pos = [0.0, CORE_CENTER[1], z0]
    free = core.add_freejoint()
    free.name = "core_free"
    (core_box,) = MODULE_BOXES[ModuleType.CORE]
    _add_box(core, "core_box", "box", core_box.half, np.zeros(3), core_box.mass_kg)

    # The MuJoCo body each module's children hang from, and where the module frame sits in it.
    mount: dict[Path, tuple[mujoco.MjsBody, np.ndarray]] = {(): (core, -CORE_CENTER)}
    for path, node in body.bfs():
        parent_body, origin = mount[path]
        for face, child in node.children:
            cpath = (*path, face)
            name = path_name(cpath)
            site = SITES[(node.type, face)]
            b = parent_body.add_body()
            b.name = name
            b.pos = origin + np.asarray(site.pos, dtype=float)
            b.quat = _quat(site.rot @ rot_y(child.rotation))
            if child.type is ModuleType.BRICK:
                (box,) = MODULE_BOXES[ModuleType.BRICK]
                _add_box(b, f"{name}_box", "box", box.half, box.center, box.mass_kg)
                mount[cpath] = (b, np.zeros(3))
            elif child.type is ModuleType.HINGE:
                mount[cpath] = (_add_hinge(spec, b, name), np.zeros(3))
            else:  # pragma: no cover - Node forbids a core below the root
                raise SimulationError(f"module at {name} has unexpected type {child.type.value}")
    return spec


def _add_hinge(spec: mujoco.MjSpec, stator: mujoco.MjsBody, name: str) -> mujoco.MjsBody:
    """Fill a hinge's stator, add its rotor body, joint, servo and sensors; return the rotor."""
    stator_box, rotor_box = MODULE_BOXES[ModuleType.HINGE]
    _add_box(
        stator, f"{name}_stator", "stator", stator_box.half, stator_box.center, stator_box.mass_kg
    )
    point = stator.add_geom()
    point.name = f"{name}_mass"
    point.type = mujoco.mjtGeom.mjGEOM_SPHERE
    point.size = [_MASS_RADIUS_M, 0.0, 0.0]
    point.mass = HINGE_ATTACH_MASS_KG
    point.contype = 0
    point.conaffinity = 0
    point.group = 3  # hidden by default in the viewer
    point.rgba = (0.2, 0.2, 0.2, 1.0)

    # The rotor body shares the module frame, so its children use module-frame coordinates.
    rotor = stator.add_body()
    rotor.name = f"{name}_rotor"
    joint = rotor.add_joint()
    joint.name = name
    joint.type = mujoco.mjtJoint.mjJNT_HINGE
    joint.pos = np.asarray(HINGE_AXIS_POS, dtype=float)
    joint.axis = np.asarray(HINGE_AXIS, dtype=float)
    joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    joint.damping = [0.0, 0.0, 0.0]
    joint.armature = 0.0
    _add_box(rotor, f"{name}_rotor", "rotor", rotor_box.half, rotor_box.center, rotor_box.mass_kg)

    act = spec.add_actuator()
    act.name = name
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.target = name
    act.set_to_position(kp=SERVO_KP, kv=SERVO_KV)  # torque = kp·(ctrl − q) − kv·q̇
    act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.ctrlrange = [-CTRL_LIMIT, CTRL_LIMIT]
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE

    # Parent-child filtering already keeps stator and rotor apart; the explicit exclude states
    # the rule of SPEC §1.1 in the model itself.
    exclude = spec.add_exclude()
    exclude.name = name
    exclude.bodyname1 = stator.name
    exclude.bodyname2 = rotor.name

    for part, body_name in (("stator", stator.name), ("rotor", rotor.name)):
        sensor = spec.add_sensor()
        sensor.name = f"{name}_{part}_floor"
        sensor.type = mujoco.mjtSensor.mjSENS_CONTACT
        sensor.objtype = mujoco.mjtObj.mjOBJ_BODY
        sensor.objname = body_name
        sensor.reftype = mujoco.mjtObj.mjOBJ_GEOM
        sensor.refname = "floor"
        sensor.intprm = [1, 0, 1]  # data = found (number of matching contacts), no reduce, num 1
    return rotor


def build_model(body: Body, clearance_m: float = 0.01) -> CompiledBody:
    """Compile ``body`` and collect the ids the episode engine needs.

    Args:
        body: the body.
        clearance_m: height of the body's lowest point above the floor at spawn.

    Returns:
        The compiled model with its ids.

    Raises:
        SimulationError: MuJoCo refused to compile the model.
    """
    spec = build_spec(body, clearance_m)
    try:
        model = spec.compile()
    except Exception as exc:  # MuJoCo raises ValueError with its compiler message
        raise SimulationError(
            f"body {body.hash[:12]} does not compile in MuJoCo: {exc}; report this body"
        ) from None
    return _collect(model, body, clearance_m)


def _collect(model: mujoco.MjModel, body: Body, clearance_m: float) -> CompiledBody:
    hinge_paths = tuple(body.hinge_paths())
    names = [path_name(p) for p in hinge_paths]
    jids = [model.joint(n).id for n in names]
    sensors = [
        [
            int(model.sensor_adr[model.sensor(f"{n}_{part}_floor").id])
            for part in ("stator", "rotor")
        ]
        for n in names
    ]
    box_geoms: list[tuple[Path, str, int]] = []
    for path, node in body.bfs():
        for box in MODULE_BOXES[node.type]:
            gname = f"{path_name(path)}_{box.part}"
            box_geoms.append((path, box.part, int(model.geom(gname).id)))
    core_id = int(model.body("core").id)
    free_id = int(model.joint("core_free").id)
    return CompiledBody(
        model=model,
        body=body,
        hinge_paths=hinge_paths,
        spawn_height_m=float(clearance_m - lowest_z(body)),
        core_body_id=core_id,
        core_qpos_adr=int(model.jnt_qposadr[free_id]),
        core_qvel_adr=int(model.jnt_dofadr[free_id]),
        hinge_qpos_adr=np.array([model.jnt_qposadr[j] for j in jids], dtype=np.int64),
        hinge_qvel_adr=np.array([model.jnt_dofadr[j] for j in jids], dtype=np.int64),
        actuator_ids=np.array([model.actuator(n).id for n in names], dtype=np.int64),
        contact_sensor_adr=np.array(sensors, dtype=np.int64).reshape(len(names), 2),
        floor_geom_id=int(model.geom("floor").id),
        box_geoms=tuple(box_geoms),
    )


def mjcf_xml(body: Body, clearance_m: float = 0.01) -> str:
    """The MJCF text of ``body``'s model: loads with ``mujoco.MjModel.from_xml_string``.

    Raises:
        SimulationError: MuJoCo refused to compile the model.
    """
    spec = build_spec(body, clearance_m)
    try:
        spec.compile()
    except Exception as exc:
        raise SimulationError(
            f"body {body.hash[:12]} does not compile in MuJoCo: {exc}; report this body"
        ) from None
    return spec.to_xml()
