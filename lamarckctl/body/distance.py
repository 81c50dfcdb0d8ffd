"""Tree edit distance between bodies: Zhang–Shasha via ``zss`` (SPEC §1.6).

The trees are ordered (children in face order). A node's label is (face from its parent, type,
rotation); the core's face is empty. Inserting or deleting a node costs 1, relabelling costs 1
when the labels differ and 0 otherwise. The costs are passed to :func:`zss.distance` explicitly:
``zss``'s default label distance changes when the optional ``editdistance`` package is present.
"""

from __future__ import annotations

from dataclasses import dataclass

import zss

from lamarckctl.body.tree import Body, Node

__all__ = ["Label", "tree_edit_distance"]

#: A node's label: (face from parent or "" for the core, module type, rotation in degrees).
Label = tuple[str, str, int]


@dataclass(frozen=True, slots=True)
class _Labelled:
    """A node of the tree handed to zss: its label and its children in face order."""

    label: Label
    children: tuple[_Labelled, ...]


def _convert(node: Node, face: str) -> _Labelled:
    kids = tuple(_convert(child, f.value) for f, child in node.children)
    return _Labelled((face, node.type.value, node.rotation), kids)


def _children(node: _Labelled) -> list[_Labelled]:
    return list(node.children)


def _unit(_node: _Labelled) -> int:
    return 1


def _relabel(a: _Labelled, b: _Labelled) -> int:
    return 0 if a.label == b.label else 1


def tree_edit_distance(a: Body, b: Body) -> int:
    """The Zhang–Shasha edit distance between two bodies, with unit costs.

    Args:
        a: the first body.
        b: the second body.

    Returns:
        The minimum number of node insertions, deletions and relabellings turning ``a`` into
        ``b`` (0 exactly when the bodies are equal; symmetric).
    """
    if a == b:
        return 0
    cost = zss.distance(
        _convert(a.root, ""),
        _convert(b.root, ""),
        get_children=_children,
        insert_cost=_unit,
        remove_cost=_unit,
        update_cost=_relabel,
    )
    return int(round(cost))
