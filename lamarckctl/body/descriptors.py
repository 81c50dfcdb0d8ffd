"""The 8 morphological descriptors of a body (SPEC §8, after Miras et al. 2018).

Every descriptor is a ratio in [0, 1] and is 0 when its denominator is 0. ``m`` is the number of
modules, the core included. Coverage, proportion and symmetry use a coarse grid:

* every module occupies one cell; the core's cell is the origin;
* a child's cell is its parent's cell plus the outward normal, in the body frame, of the parent
  face it hangs on. For this purpose every rotation is rounded *down* to a multiple of 90°
  (45° counts as 0°, 135° as 90°, ...), so every normal is a unit grid step;
* modules whose cells coincide count once; the cell keeps the module first in BFS order;
* the bounding box is that of the occupied cells, its sides counted in cells.

The body frame is the world frame at spawn (the core is placed with identity orientation), so
z is vertical and the two vertical mirror planes through the core are x = 0 and y = 0.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields

import numpy as np

from lamarckctl.body.modules import ALLOWED_FACES, MAX_PARTS, SITES, ModuleType, rot_y
from lamarckctl.body.tree import Body, Path

__all__ = ["Descriptors", "DESCRIPTOR_NAMES", "descriptors", "descriptor_distance", "grid_cells"]

Cell = tuple[int, int, int]


@dataclass(frozen=True, slots=True)
class Descriptors:
    """The descriptor vector of one body; every field is in [0, 1].

    Attributes:
        branching: modules with every allowed face filled (core: 4, brick: 5) / floor(m / 5).
        limbs: non-core leaves / l_max (the most leaves a tree of m modules can have).
        length_of_limbs: non-core modules with exactly one child / (m - 2).
        coverage: occupied grid cells / cells of their bounding box.
        joints: hinges that have a child / floor((m - 1) / 2), capped at 1.
        proportion: shortest / longest side of the bounding box in the ground plane.
        symmetry: the better of the two vertical mirror planes through the core: off-plane cells
            whose mirror cell holds a module of the same type / off-plane cells.
        size: m / 25.
    """

    branching: float
    limbs: float
    length_of_limbs: float
    coverage: float
    joints: float
    proportion: float
    symmetry: float
    size: float

    def as_array(self) -> np.ndarray:
        """The 8 values (8,) as float64, in field order."""
        return np.array(astuple(self), dtype=float)

    def as_dict(self) -> dict[str, float]:
        """``{name: value}`` in field order."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_array(cls, values: np.ndarray) -> Descriptors:
        """The inverse of :meth:`as_array`."""
        arr = np.asarray(values, dtype=float).reshape(-1)
        if arr.shape != (len(DESCRIPTOR_NAMES),):
            raise ValueError(f"expected {len(DESCRIPTOR_NAMES)} values, got shape {arr.shape}")
        return cls(*(float(v) for v in arr))


#: The descriptor names in vector order.
DESCRIPTOR_NAMES: tuple[str, ...] = tuple(f.name for f in fields(Descriptors))

_UP = np.array([0.0, 1.0, 0.0])


def _ratio(num: float, den: float) -> float:
    return float(num) / float(den) if den > 0 else 0.0


def _max_leaves(m: int) -> int:
    """l_max: the most non-core leaves a body of ``m`` modules can have (SPEC §8)."""
    if m <= 5:
        return m - 1
    q, r = divmod(m - 5, 5)
    return 4 + 4 * q + max(0, r - 1)


def grid_cells(body: Body) -> dict[Path, Cell]:
    """The grid cell of every module, keyed by path in BFS order (before de-duplication)."""
    cells: dict[Path, Cell] = {(): (0, 0, 0)}
    orient: dict[Path, np.ndarray] = {(): np.eye(3)}
    for path, node in body.bfs():
        for face, child in node.children:
            cpath = (*path, face)
            site_rot = orient[path] @ SITES[(node.type, face)].rot
            step = np.rint(site_rot @ _UP).astype(int)
            px, py, pz = cells[path]
            cells[cpath] = (px + int(step[0]), py + int(step[1]), pz + int(step[2]))
            # Rounding each rotation down to a right angle keeps every frame axis-aligned.
            orient[cpath] = site_rot @ rot_y(90 * (child.rotation // 90))
    return cells


def _symmetry(occupied: dict[Cell, ModuleType]) -> float:
    best = 0.0
    for axis in (0, 1):  # the vertical planes x = 0 and y = 0
        off = [c for c in occupied if c[axis] != 0]
        matched = 0
        for c in off:
            mirror = list(c)
            mirror[axis] = -mirror[axis]
            if occupied.get((mirror[0], mirror[1], mirror[2])) is occupied[c]:
                matched += 1
        best = max(best, _ratio(matched, len(off)))
    return best


def descriptors(body: Body) -> Descriptors:
    """The 8 descriptors of ``body`` (SPEC §8).

    Args:
        body: any body (values are in [0, 1] for bodies within the limits; ``size`` exceeds 1
            only for bodies over the 25-part cap).

    Returns:
        The descriptor vector.
    """
    nodes = list(body.bfs())
    m = len(nodes)
    full = sum(
        1
        for _, n in nodes
        if n.type is not ModuleType.HINGE and len(n.children) == len(ALLOWED_FACES[n.type])
    )
    leaves = sum(1 for p, n in nodes if p and not n.children)
    one_child = sum(1 for p, n in nodes if p and len(n.children) == 1)
    active = sum(1 for _, n in nodes if n.type is ModuleType.HINGE and n.children)

    occupied: dict[Cell, ModuleType] = {}
    for path, cell in grid_cells(body).items():
        occupied.setdefault(cell, body.get(path).type)
    coords = np.array(list(occupied), dtype=int)
    extent = coords.max(axis=0) - coords.min(axis=0) + 1
    ground = sorted(int(v) for v in extent[:2])

    return Descriptors(
        branching=_ratio(full, m // 5),
        limbs=_ratio(leaves, _max_leaves(m)),
        length_of_limbs=_ratio(one_child, m - 2),
        coverage=_ratio(len(occupied), int(np.prod(extent))),
        # A chain of hinges can have more active hinges than floor((m-1)/2); cap to stay in [0, 1].
        joints=min(1.0, _ratio(active, (m - 1) // 2)),
        proportion=_ratio(ground[0], ground[1]),
        symmetry=_symmetry(occupied),
        size=m / MAX_PARTS,
    )


def descriptor_distance(a: Descriptors, b: Descriptors) -> float:
    """Euclidean distance between two descriptor vectors (the paper's similarity metric)."""
    return float(np.linalg.norm(a.as_array() - b.as_array()))
