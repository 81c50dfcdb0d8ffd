"""Random bodies and the variation operators: mutation and crossover (SPEC §1.4–1.5).

Every function takes an explicit :class:`numpy.random.Generator`, returns a new body within the
limits (:func:`~lamarckctl.body.limits.apply_limits`) and never changes its inputs. Draws are
made in a fixed order (depth first, faces in face order), so the same generator state always
gives the same body.
"""

from __future__ import annotations

import numpy as np

from lamarckctl.body.limits import apply_limits
from lamarckctl.body.modules import ALLOWED_FACES, MAX_RANDOM_DEPTH, ROTATIONS_DEG, Face, ModuleType
from lamarckctl.body.tree import Body, Node, Path
from lamarckctl.errors import ConfigError

__all__ = ["random_tree", "random_subtree", "mutate", "crossover"]

#: The outcomes drawn uniformly for each face of a random tree (None = leave it empty).
_FACE_DRAW: tuple[ModuleType | None, ...] = (ModuleType.BRICK, ModuleType.HINGE, None)
#: The module types of a mutation's leaves.
_LEAF_TYPES: tuple[ModuleType, ...] = (ModuleType.BRICK, ModuleType.HINGE)
#: Probability that each face of a mutation's new module gets a leaf (SPEC §1.5).
_LEAF_PROB = 2.0 / 3.0


def _rotation(rng: np.random.Generator) -> int:
    return ROTATIONS_DEG[int(rng.integers(len(ROTATIONS_DEG)))]


def _grow(mtype: ModuleType, rotation: int, levels_left: int, rng: np.random.Generator) -> Node:
    """A module with random children on each allowed face, ``levels_left`` levels below it."""
    kids: list[tuple[Face, Node]] = []
    if levels_left > 0:
        for face in ALLOWED_FACES[mtype]:
            drawn = _FACE_DRAW[int(rng.integers(len(_FACE_DRAW)))]
            if drawn is None:
                continue
            kids.append((face, _grow(drawn, _rotation(rng), levels_left - 1, rng)))
    return Node(mtype, rotation, tuple(kids))


def random_tree(depth: int, rng: np.random.Generator) -> Body:
    """A random body of at most ``depth`` levels, the core being level 1 (SPEC §1.4).

    Each allowed face of a module, in face order, draws uniformly from {brick, hinge, none};
    a drawn child gets a uniform rotation out of the 8 and recurses until the depth is reached.
    The limits are applied last.

    Args:
        depth: the number of levels (>= 1; 1 gives the core alone).
        rng: the random generator.

    Returns:
        A body within the limits (possibly non-viable).

    Raises:
        ConfigError: ``depth`` is not 1..MAX_RANDOM_DEPTH.
    """
    if not isinstance(depth, int | np.integer) or not 1 <= depth <= MAX_RANDOM_DEPTH:
        raise ConfigError(
            f"depth must be 1..{MAX_RANDOM_DEPTH} levels (the core is level 1), got {depth!r}"
        )
    return apply_limits(Body(_grow(ModuleType.CORE, 0, int(depth) - 1, rng)))


def random_subtree(rng: np.random.Generator) -> Node | None:
    """The replacement a mutation puts on the emptied face, or None for an empty face.

    With probability 1/3 each: nothing, a new brick, or a new hinge; the new module gets a
    random rotation and each of its allowed faces gets a leaf (brick or hinge, uniform, random
    rotation) with probability 2/3 (SPEC §1.5).
    """
    choice = int(rng.integers(3))
    if choice == 0:
        return None
    mtype = ModuleType.BRICK if choice == 1 else ModuleType.HINGE
    rotation = _rotation(rng)
    kids: list[tuple[Face, Node]] = []
    for face in ALLOWED_FACES[mtype]:
        if rng.random() < _LEAF_PROB:
            leaf = _LEAF_TYPES[int(rng.integers(len(_LEAF_TYPES)))]
            kids.append((face, Node(leaf, _rotation(rng))))
    return Node(mtype, rotation, tuple(kids))


def _non_core_paths(body: Body) -> list[Path]:
    return [p for p in body.paths() if p]


def mutate(body: Body, rng: np.random.Generator) -> Body:
    """Replace one random module's subtree by a small random one (SPEC §1.5).

    A non-core module is picked uniformly (BFS order indexes the choice) and deleted with its
    subtree; the emptied face then gets :func:`random_subtree`. A body that is only the core
    gets a random depth-2 tree instead. The limits are applied last.

    Args:
        body: the parent; it is not changed.
        rng: the random generator.

    Returns:
        The mutated body, within the limits.
    """
    paths = _non_core_paths(body)
    if not paths:
        return random_tree(2, rng)
    target = paths[int(rng.integers(len(paths)))]
    return apply_limits(body.replace(target, random_subtree(rng)))


def crossover(a: Body, b: Body, rng: np.random.Generator) -> Body:
    """A's body with one of B's branches, then the limits, then :func:`mutate` (SPEC §1.5).

    A uniform non-core node is picked in A and one in B; A's subtree at its node is replaced by
    B's subtree, keeping A's face. When either parent is only a core there is no branch to swap
    and the child before mutation is A.

    Args:
        a: parent A (gives the body); not changed.
        b: parent B (gives the branch); not changed.
        rng: the random generator.

    Returns:
        The mutated child, within the limits.
    """
    paths_a, paths_b = _non_core_paths(a), _non_core_paths(b)
    child = a
    if paths_a and paths_b:
        at = paths_a[int(rng.integers(len(paths_a)))]
        branch = b.get(paths_b[int(rng.integers(len(paths_b)))])
        child = apply_limits(a.replace(at, branch))
    return mutate(child, rng)
