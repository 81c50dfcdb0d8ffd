"""Forward kinematics of a body at rest (all hinge angles 0): the pose of every module and box.

Frames are in the *body frame*: the core's module frame at the origin with identity orientation.
The simulator places that frame in the world (SPEC §2); collision repair and descriptors use it
as is. A child's frame is ``parent frame ∘ site transform ∘ R_y(rotation)`` (SPEC §1.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lamarckctl.body.modules import MODULE_BOXES, SITES, Face, ModuleType, rot_y
from lamarckctl.body.tree import Body, Node, Path

__all__ = ["Frame", "BoxPose", "module_frames", "child_frame", "box_poses", "lowest_z"]


@dataclass(frozen=True)
class Frame:
    """A rigid transform: world = rot @ local + pos.

    Attributes:
        rot: rotation matrix (3, 3).
        pos: translation (3,), metres.
    """

    rot: np.ndarray
    pos: np.ndarray

    @classmethod
    def identity(cls) -> Frame:
        return cls(np.eye(3), np.zeros(3))

    def apply(self, local: np.ndarray) -> np.ndarray:
        """Map a point (3,) or points (k, 3) from this frame to the outer frame."""
        return np.asarray(local) @ self.rot.T + self.pos


@dataclass(frozen=True)
class BoxPose:
    """One box of one module, posed in the body frame.

    Attributes:
        path: the module's path.
        module: the module type.
        part: ``box``, ``stator`` or ``rotor``.
        half: half-extents (3,), metres.
        center: centre (3,) in the body frame.
        rot: orientation (3, 3) in the body frame.
    """

    path: Path
    module: ModuleType
    part: str
    half: np.ndarray
    center: np.ndarray
    rot: np.ndarray


def child_frame(parent: Frame, parent_type: ModuleType, face: Face, rotation_deg: int) -> Frame:
    """The frame of a child with ``rotation_deg`` attached on ``face`` of a ``parent_type``."""
    site = SITES[(parent_type, face)]
    rot = parent.rot @ site.rot @ rot_y(rotation_deg)
    pos = parent.rot @ np.asarray(site.pos) + parent.pos
    return Frame(rot, pos)


def module_frames(body: Body) -> dict[Path, Frame]:
    """The frame of every module, keyed by path, in BFS order."""
    frames: dict[Path, Frame] = {(): Frame.identity()}
    for path, node in body.bfs():
        f = frames[path]
        for face, child in node.children:
            frames[(*path, face)] = child_frame(f, node.type, face, child.rotation)
    return frames


def boxes_of(path: Path, node: Node, frame: Frame) -> list[BoxPose]:
    """The posed boxes of one module given its frame."""
    out = []
    for spec in MODULE_BOXES[node.type]:
        out.append(
            BoxPose(
                path=path,
                module=node.type,
                part=spec.part,
                half=np.asarray(spec.half, dtype=float),
                center=frame.apply(np.asarray(spec.center, dtype=float)),
                rot=frame.rot,
            )
        )
    return out


def box_poses(body: Body) -> list[BoxPose]:
    """Every box of the body in BFS order of modules (a hinge gives stator then rotor)."""
    frames = module_frames(body)
    out: list[BoxPose] = []
    for path, node in body.bfs():
        out.extend(boxes_of(path, node, frames[path]))
    return out


_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)


def lowest_z(body: Body) -> float:
    """The lowest z of any box corner in the body frame (metres)."""
    zmin = np.inf
    for b in box_poses(body):
        corners = (_CORNERS * b.half) @ b.rot.T + b.center
        zmin = min(zmin, float(corners[:, 2].min()))
    return zmin
