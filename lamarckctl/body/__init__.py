"""Bodies: modular robots as tree genotypes (pure code, no simulator).

A body is a tree of modules (core, brick, hinge) rooted at the core; each edge carries the
parent's face and each module its rotation. This package holds the modules' geometry, the tree
value and its JSON codec, forward kinematics, the limits (collision repair with python-fcl, part
and hinge caps), the random generator and variation operators, the tree edit distance and the
morphological descriptors (SPEC §1, §8).
"""

from lamarckctl.body.kinematics import BoxPose, Frame, box_poses, lowest_z, module_frames
from lamarckctl.body.modules import (
    ALLOWED_FACES,
    FACE_ORDER,
    MAX_HINGES,
    MAX_PARTS,
    MIN_HINGES,
    ROTATIONS_DEG,
    Face,
    ModuleType,
)
from lamarckctl.body.tree import Body, Node, Path, Signature, path_name

__all__ = [
    "ALLOWED_FACES",
    "FACE_ORDER",
    "MAX_HINGES",
    "MAX_PARTS",
    "MIN_HINGES",
    "ROTATIONS_DEG",
    "Body",
    "BoxPose",
    "Face",
    "Frame",
    "ModuleType",
    "Node",
    "Path",
    "Signature",
    "box_poses",
    "lowest_z",
    "module_frames",
    "path_name",
]
