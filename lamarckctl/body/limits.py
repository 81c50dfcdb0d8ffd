"""The limits applied after every operator (SPEC §1.2): collision repair, then part caps.

Order matters and is fixed: first :func:`~lamarckctl.body.collision.repair_collisions`, then a
breadth-first rebuild that keeps at most :data:`~lamarckctl.body.modules.MAX_PARTS` modules
(core included) and :data:`~lamarckctl.body.modules.MAX_HINGES` hinges. Viability (at least
:data:`~lamarckctl.body.modules.MIN_HINGES` hinges) is not a limit: non-viable bodies are kept
and :attr:`Body.viable <lamarckctl.body.tree.Body.viable>` says so.
"""

from __future__ import annotations

from collections import deque

from lamarckctl.body.collision import repair_collisions
from lamarckctl.body.modules import MAX_HINGES, MAX_PARTS, ModuleType
from lamarckctl.body.tree import Body, Node, Path

__all__ = ["apply_limits", "enforce_part_limits", "within_limits"]


def enforce_part_limits(
    body: Body, max_parts: int = MAX_PARTS, max_hinges: int = MAX_HINGES
) -> Body:
    """Rebuild ``body`` breadth-first, dropping children that would break the caps.

    A child that would push the module count over ``max_parts`` is dropped with its subtree; so
    is a hinge that would push the hinge count over ``max_hinges``. Dropping a child does not
    stop its later siblings (a brick after a dropped hinge is still kept if parts allow).

    Args:
        body: any body; it is not changed.
        max_parts: the most modules, the core included.
        max_hinges: the most hinges.

    Returns:
        The capped body (``body`` itself when nothing was dropped).
    """
    parts, hinges = 1, 0
    kept: set[Path] = {()}
    queue: deque[tuple[Path, Node]] = deque([((), body.root)])
    while queue:
        path, node = queue.popleft()
        for face, child in node.children:
            is_hinge = child.type is ModuleType.HINGE
            if parts + 1 > max_parts or (is_hinge and hinges + 1 > max_hinges):
                continue
            parts += 1
            hinges += is_hinge
            cpath = (*path, face)
            kept.add(cpath)
            queue.append((cpath, child))
    return body if parts == body.n_modules else body.keep(kept)


def apply_limits(body: Body) -> Body:
    """Collision repair, then the 25-part / 12-hinge caps (SPEC §1.2, in that order).

    Args:
        body: any body; it is not changed.

    Returns:
        A collision-free body within the caps; equal to ``body`` when it already was.
    """
    return enforce_part_limits(repair_collisions(body))


def within_limits(body: Body) -> bool:
    """True when the limits would leave ``body`` unchanged."""
    return apply_limits(body) == body
