"""Collision repair: drop every part that would penetrate the body built so far (SPEC §1.3).

The body is rebuilt breadth-first from the core. Each child is tried against the boxes already
placed; if any of its boxes penetrates a box of a module that is not its parent, it is dropped
with its whole subtree. (Its own children are not placed yet, so "not its parent or its child"
reduces to "not its parent" at the moment of the test; the child is excluded later, when it is
tried against this module.) The two boxes of one hinge belong to the same module and are never
tested against each other.

Penetration is measured with python-fcl's box-box collision with contacts, whose penetration
depth is the separating-axis overlap. Only a depth above :data:`PENETRATION_TOL_M` counts:
faces that merely touch report 0 up to floating-point noise (about 1e-17 m), which the authors'
code counted as collisions and we do not.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lamarckctl.body.kinematics import BoxPose, Frame, box_poses, boxes_of, child_frame
from lamarckctl.body.tree import Body, Node, Path

if TYPE_CHECKING:
    import fcl

__all__ = [
    "PENETRATION_TOL_M",
    "penetration_depth",
    "repair_collisions",
    "find_collisions",
]

#: Penetration depth (metres) above which two boxes collide; touching faces stay below it.
PENETRATION_TOL_M = 1e-6


@dataclass(frozen=True, slots=True)
class _Placed:
    """A posed box with its fcl object, built once and reused for every test against it."""

    owner: Path
    center: np.ndarray
    radius: float
    obj: fcl.CollisionObject


def _place(box: BoxPose) -> _Placed:
    # Imported where used: reading a store (which names the body's modules) needs no fcl.
    import fcl

    geom = fcl.Box(*(2.0 * box.half))
    obj = fcl.CollisionObject(geom, fcl.Transform(box.rot, box.center))
    return _Placed(box.path, box.center, float(np.linalg.norm(box.half)), obj)


def _depth(a: _Placed, b: _Placed) -> float:
    # Bounding spheres that do not meet cannot hold penetrating boxes; this skips most pairs.
    gap = float(np.linalg.norm(a.center - b.center)) - a.radius - b.radius
    if gap > 0.0:
        return 0.0
    import fcl

    request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
    result = fcl.CollisionResult()
    if fcl.collide(a.obj, b.obj, request, result) == 0:
        return 0.0
    return max((c.penetration_depth for c in result.contacts), default=0.0)


def penetration_depth(a: BoxPose, b: BoxPose) -> float:
    """How deep two posed boxes overlap, in metres (0 when they are apart or only touch).

    Args:
        a: the first box.
        b: the second box.

    Returns:
        The penetration depth (>= 0) reported by fcl's box-box test.
    """
    return _depth(_place(a), _place(b))


def _adjacent(p: Path, q: Path) -> bool:
    """True when the modules at ``p`` and ``q`` are the same or parent and child."""
    if len(p) < len(q):
        p, q = q, p
    return p[: len(q)] == q and len(p) - len(q) <= 1


def repair_collisions(body: Body) -> Body:
    """The body without the parts that would penetrate the parts placed before them.

    Children are tried in BFS order (children in face order); a child that penetrates a box of
    a non-adjacent module already placed is removed with its subtree. Later siblings are still
    tried.

    Args:
        body: any body; it is not changed.

    Returns:
        A body whose boxes have no penetrating pair between non-adjacent modules; ``body``
        itself when nothing had to be removed.
    """
    placed: list[_Placed] = [_place(b) for b in boxes_of((), body.root, Frame.identity())]
    kept: set[Path] = {()}
    dropped = False
    queue: deque[tuple[Path, Node, Frame]] = deque([((), body.root, Frame.identity())])
    while queue:
        path, node, frame = queue.popleft()
        for face, child in node.children:
            cpath = (*path, face)
            cframe = child_frame(frame, node.type, face, child.rotation)
            candidates = [_place(b) for b in boxes_of(cpath, child, cframe)]
            hit = any(
                _depth(c, p) > PENETRATION_TOL_M
                for c in candidates
                for p in placed
                if p.owner != path
            )
            if hit:
                dropped = True
                continue
            placed.extend(candidates)
            kept.add(cpath)
            queue.append((cpath, child, cframe))
    return body.keep(kept) if dropped else body


def find_collisions(body: Body) -> list[tuple[Path, Path, float]]:
    """Every penetrating pair of boxes of non-adjacent modules, for reports and checks.

    Args:
        body: the body to inspect.

    Returns:
        ``(path_a, path_b, depth_m)`` for each penetrating box pair, ``path_a`` placed first in
        BFS order; empty for a collision-free body.
    """
    boxes = [_place(b) for b in box_poses(body)]
    hits: list[tuple[Path, Path, float]] = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            if _adjacent(a.owner, b.owner):
                continue
            d = _depth(a, b)
            if d > PENETRATION_TOL_M:
                hits.append((a.owner, b.owner, d))
    return hits
