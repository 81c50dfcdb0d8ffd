"""Bodies: modular robots as tree genotypes (pure code, no simulator).

A body is a tree of modules (core, brick, hinge) rooted at the core; each edge carries the
parent's face and each module its rotation. This package holds the modules' geometry, the tree
value and its JSON codec, forward kinematics, the limits (collision repair with python-fcl, part
and hinge caps), the random generator and variation operators, the tree edit distance, the
morphological descriptors and three reference bodies (SPEC §1, §8).
"""

from lamarckctl.body.collision import (
    PENETRATION_TOL_M,
    find_collisions,
    penetration_depth,
    repair_collisions,
)
from lamarckctl.body.descriptors import (
    DESCRIPTOR_NAMES,
    Descriptors,
    descriptor_distance,
    descriptors,
    grid_cells,
)
from lamarckctl.body.distance import tree_edit_distance
from lamarckctl.body.examples import EXAMPLE_NAMES, example
from lamarckctl.body.kinematics import BoxPose, Frame, box_poses, lowest_z, module_frames
from lamarckctl.body.limits import apply_limits, enforce_part_limits, within_limits
from lamarckctl.body.modules import (
    ALLOWED_FACES,
    FACE_ORDER,
    MAX_HINGES,
    MAX_PARTS,
    MAX_RANDOM_DEPTH,
    MIN_HINGES,
    ROTATIONS_DEG,
    Face,
    ModuleType,
)
from lamarckctl.body.operators import crossover, mutate, random_subtree, random_tree
from lamarckctl.body.tree import (
    MAX_INPUT_CHARS,
    MAX_INPUT_LEVELS,
    MAX_INPUT_MODULES,
    Body,
    Node,
    Path,
    Signature,
    path_name,
)

__all__ = [
    "ALLOWED_FACES",
    "DESCRIPTOR_NAMES",
    "EXAMPLE_NAMES",
    "FACE_ORDER",
    "MAX_HINGES",
    "MAX_INPUT_CHARS",
    "MAX_INPUT_LEVELS",
    "MAX_INPUT_MODULES",
    "MAX_PARTS",
    "MAX_RANDOM_DEPTH",
    "MIN_HINGES",
    "PENETRATION_TOL_M",
    "ROTATIONS_DEG",
    "Body",
    "BoxPose",
    "Descriptors",
    "Face",
    "Frame",
    "ModuleType",
    "Node",
    "Path",
    "Signature",
    "apply_limits",
    "box_poses",
    "crossover",
    "descriptor_distance",
    "descriptors",
    "enforce_part_limits",
    "example",
    "find_collisions",
    "grid_cells",
    "lowest_z",
    "module_frames",
    "mutate",
    "path_name",
    "penetration_depth",
    "random_subtree",
    "random_tree",
    "repair_collisions",
    "tree_edit_distance",
    "within_limits",
]
