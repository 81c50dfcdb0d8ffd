"""The three module types, their faces, geometry and attachment sites (SPEC §1.1).

All lengths are metres; MuJoCo box sizes are *half*-extents. Every module grows along its own
local +y axis from the point where it attaches to its parent. Numbers follow the authors' ARIEL
framework.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from lamarckctl.bounds import MAX_RANDOM_DEPTH as _MAX_RANDOM_DEPTH

__all__ = [
    "ModuleType",
    "Face",
    "FACE_ORDER",
    "ALLOWED_FACES",
    "ROTATIONS_DEG",
    "BoxSpec",
    "MODULE_BOXES",
    "MODULE_MASS_KG",
    "HINGE_ATTACH_MASS_KG",
    "HINGE_AXIS_POS",
    "HINGE_AXIS",
    "SITES",
    "Site",
    "MAX_PARTS",
    "MAX_HINGES",
    "MIN_HINGES",
    "rot_x",
    "rot_y",
    "rot_z",
]


class ModuleType(str, Enum):
    """A module's kind."""

    CORE = "core"
    BRICK = "brick"
    HINGE = "hinge"


class Face(str, Enum):
    """A face of a module where a child may attach."""

    FRONT = "FRONT"
    BACK = "BACK"
    LEFT = "LEFT"
    RIGHT = "RIGHT"
    TOP = "TOP"
    BOTTOM = "BOTTOM"


#: The fixed order of children; it defines every traversal ("BFS order", SPEC §1.2).
FACE_ORDER: tuple[Face, ...] = (
    Face.FRONT,
    Face.BACK,
    Face.LEFT,
    Face.RIGHT,
    Face.TOP,
    Face.BOTTOM,
)
FACE_INDEX: dict[Face, int] = {f: i for i, f in enumerate(FACE_ORDER)}

#: The faces each module type offers to children, in face order.
ALLOWED_FACES: dict[ModuleType, tuple[Face, ...]] = {
    ModuleType.CORE: (Face.FRONT, Face.BACK, Face.LEFT, Face.RIGHT),
    ModuleType.BRICK: (Face.FRONT, Face.LEFT, Face.RIGHT, Face.TOP, Face.BOTTOM),
    ModuleType.HINGE: (Face.FRONT,),
}

#: Allowed rotations of bricks and hinges about their own +y axis, in degrees.
ROTATIONS_DEG: tuple[int, ...] = (0, 45, 90, 135, 180, 225, 270, 315)

#: Body limits (SPEC §1.2): parts including the core, hinges, and the viability threshold.
MAX_PARTS = 25
MAX_HINGES = 12
MIN_HINGES = 4
#: The deepest random tree drawn: :data:`lamarckctl.bounds.MAX_RANDOM_DEPTH` (kept there so that
#: reading a config needs no numpy).
MAX_RANDOM_DEPTH = _MAX_RANDOM_DEPTH


def rot_x(deg: float) -> np.ndarray:
    """Rotation matrix (3, 3) about x by ``deg`` degrees."""
    c, s = _cos_sin(deg)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(deg: float) -> np.ndarray:
    """Rotation matrix (3, 3) about y by ``deg`` degrees."""
    c, s = _cos_sin(deg)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(deg: float) -> np.ndarray:
    """Rotation matrix (3, 3) about z by ``deg`` degrees."""
    c, s = _cos_sin(deg)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _cos_sin(deg: float) -> tuple[float, float]:
    # Exact values at multiples of 90° keep kinematics free of 1e-17 noise at right angles.
    d = deg % 360
    exact = {0: (1.0, 0.0), 90: (0.0, 1.0), 180: (-1.0, 0.0), 270: (0.0, -1.0)}
    if d in exact:
        return exact[d]  # type: ignore[index]
    r = np.deg2rad(d)
    return float(np.cos(r)), float(np.sin(r))


@dataclass(frozen=True)
class BoxSpec:
    """One collision/visual box of a module, in the module frame.

    Attributes:
        part: ``box`` (core, brick), ``stator`` or ``rotor`` (hinge).
        half: half-extents (3,) in metres.
        center: centre (3,) in the module frame, metres.
        mass_kg: mass of the box.
    """

    part: str
    half: tuple[float, float, float]
    center: tuple[float, float, float]
    mass_kg: float


MODULE_BOXES: dict[ModuleType, tuple[BoxSpec, ...]] = {
    ModuleType.CORE: (BoxSpec("box", (0.10, 0.10, 0.10), (0.0, 0.10, 0.0), 1.0),),
    ModuleType.BRICK: (BoxSpec("box", (0.05, 0.05, 0.05), (0.0, 0.05, 0.0), 0.055),),
    ModuleType.HINGE: (
        BoxSpec("stator", (0.02475, 0.0297, 0.02475), (0.0, 0.03, 0.0), 0.02),
        BoxSpec("rotor", (0.025, 0.02, 0.025), (0.0, 0.08, 0.0), 0.04),
    ),
}

#: Extra point mass of a hinge at its attachment point (module-frame origin).
HINGE_ATTACH_MASS_KG = 0.06

#: Total mass of each module type.
MODULE_MASS_KG: dict[ModuleType, float] = {
    ModuleType.CORE: 1.0,
    ModuleType.BRICK: 0.055,
    ModuleType.HINGE: 0.12,
}

#: The hinge joint passes through the stator/rotor interface along the rotor's local z.
HINGE_AXIS_POS: tuple[float, float, float] = (0.0, 0.06, 0.0)
HINGE_AXIS: tuple[float, float, float] = (0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Site:
    """An attachment site: where a child's frame sits in its parent's module frame.

    Attributes:
        pos: position (3,) in the parent module frame.
        rot: rotation (3, 3) that maps the child's +y to the face's outward normal.
    """

    pos: tuple[float, float, float]
    rot: np.ndarray


SITES: dict[tuple[ModuleType, Face], Site] = {
    (ModuleType.CORE, Face.FRONT): Site((0.0, 0.20, -0.05), rot_z(0)),
    (ModuleType.CORE, Face.BACK): Site((0.0, 0.0, -0.05), rot_z(180)),
    (ModuleType.CORE, Face.LEFT): Site((-0.10, 0.10, -0.05), rot_z(90)),
    (ModuleType.CORE, Face.RIGHT): Site((0.10, 0.10, -0.05), rot_z(-90)),
    (ModuleType.BRICK, Face.FRONT): Site((0.0, 0.10, 0.0), rot_z(0)),
    (ModuleType.BRICK, Face.LEFT): Site((-0.05, 0.05, 0.0), rot_z(90)),
    (ModuleType.BRICK, Face.RIGHT): Site((0.05, 0.05, 0.0), rot_z(-90)),
    (ModuleType.BRICK, Face.TOP): Site((0.0, 0.05, 0.05), rot_x(90)),
    (ModuleType.BRICK, Face.BOTTOM): Site((0.0, 0.05, -0.05), rot_x(-90)),
    (ModuleType.HINGE, Face.FRONT): Site((0.0, 0.10, 0.0), rot_z(0)),
}
