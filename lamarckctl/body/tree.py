"""The tree genotype: a body is an immutable tree of modules rooted at the core (SPEC §1.2).

A node is a module (type, rotation) with children keyed by the parent's face, always kept in
:data:`~lamarckctl.body.modules.FACE_ORDER`. A node's *path* is the tuple of faces from the core
to it (the core's path is ``()``); paths name every element of the body, in the MJCF too.
Bodies are values: every operation returns a new body and never changes its input.
"""

from __future__ import annotations

import hashlib
import json
from collections import deque
from collections.abc import Collection, Iterator
from dataclasses import dataclass, field
from typing import Any

from lamarckctl.body.modules import (
    ALLOWED_FACES,
    FACE_INDEX,
    MAX_PARTS,
    MIN_HINGES,
    ROTATIONS_DEG,
    Face,
    ModuleType,
)
from lamarckctl.errors import GenotypeError
from lamarckctl.wording import plural

__all__ = [
    "Node",
    "Body",
    "Path",
    "Signature",
    "path_name",
    "MAX_INPUT_MODULES",
    "MAX_INPUT_LEVELS",
    "MAX_INPUT_CHARS",
]

#: Bodies read from JSON may break the limits (``body show`` shows them as given), but not
#: without bound: at most this many modules (ten times the part limit) ...
MAX_INPUT_MODULES = 10 * MAX_PARTS
#: ... and this many levels, the core being level 1 (a chain of 25 parts has 25).
MAX_INPUT_LEVELS = 4 * MAX_PARTS
#: The longest body JSON text read, in characters (a body of MAX_INPUT_MODULES modules, indented,
#: is about 40 000).
MAX_INPUT_CHARS = 1_000_000
#: A number in body JSON has at most this many characters (rotations are at most 3 digits).
_MAX_NUMBER_CHARS = 20

Path = tuple[Face, ...]
#: A hinge's path signature: (face, type, rotation) of every edge from the core to it (SPEC §6).
Signature = tuple[tuple[str, str, int], ...]

_FACE_ABBREV = {
    Face.FRONT: "F",
    Face.BACK: "B",
    Face.LEFT: "L",
    Face.RIGHT: "R",
    Face.TOP: "T",
    Face.BOTTOM: "D",
}


def path_name(path: Path) -> str:
    """A short stable name for a path: ``core`` for the root, else e.g. ``core_F_L_T``."""
    return "core" + "".join("_" + _FACE_ABBREV[f] for f in path)


@dataclass(frozen=True, slots=True)
class Node:
    """One module and its subtree.

    Attributes:
        type: the module type.
        rotation: roll about the module's own +y axis in degrees (one of ``ROTATIONS_DEG``);
            always 0 for the core.
        children: ``(face, child)`` pairs, sorted in face order, one per face at most.
    """

    type: ModuleType
    rotation: int = 0
    children: tuple[tuple[Face, Node], ...] = field(default=())

    def __post_init__(self) -> None:
        if self.rotation not in ROTATIONS_DEG:
            raise GenotypeError(
                f"rotation {self.rotation!r} of a {self.type.value} is not allowed; "
                f"use one of {list(ROTATIONS_DEG)}"
            )
        if self.type is ModuleType.CORE and self.rotation != 0:
            raise GenotypeError("the core has no rotation; remove it or set it to 0")
        allowed = ALLOWED_FACES[self.type]
        seen: set[Face] = set()
        for face, child in self.children:
            if face not in allowed:
                raise GenotypeError(
                    f"face {face.value} is not allowed on a {self.type.value}; "
                    f"allowed: {', '.join(f.value for f in allowed)}"
                )
            if face in seen:
                raise GenotypeError(f"face {face.value} of a {self.type.value} is used twice")
            if child.type is ModuleType.CORE:
                raise GenotypeError("a core module can only be the root of a body")
            seen.add(face)
        ordered = tuple(sorted(self.children, key=lambda fc: FACE_INDEX[fc[0]]))
        if ordered != self.children:
            object.__setattr__(self, "children", ordered)

    def child(self, face: Face) -> Node | None:
        """The child on ``face``, or None."""
        for f, c in self.children:
            if f is face:
                return c
        return None

    def with_child(self, face: Face, child: Node | None) -> Node:
        """This node with ``child`` on ``face`` (None removes the child there)."""
        kids = [(f, c) for f, c in self.children if f is not face]
        if child is not None:
            kids.append((face, child))
        return Node(self.type, self.rotation, tuple(kids))

    def size(self) -> int:
        """Number of modules in this subtree, itself included."""
        return 1 + sum(c.size() for _, c in self.children)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"type": self.type.value}
        if self.type is not ModuleType.CORE:
            d["rotation"] = self.rotation
        if self.children:
            d["children"] = [{"face": f.value, **c.to_dict()} for f, c in self.children]
        return d


def _node_from_dict(obj: Any, where: str) -> Node:
    if not isinstance(obj, dict):
        raise GenotypeError(f"{where}: expected an object with 'type', got {type(obj).__name__}")
    unknown = set(obj) - {"type", "rotation", "children", "face"}
    if unknown:
        raise GenotypeError(f"{where}: unknown {plural(len(unknown), 'key')} {sorted(unknown)}")
    try:
        mtype = ModuleType(obj.get("type"))
    except ValueError:
        raise GenotypeError(
            f"{where}: unknown module type {obj.get('type')!r}; use core, brick or hinge"
        ) from None
    rotation = obj.get("rotation", 0)
    if not isinstance(rotation, int) or isinstance(rotation, bool):
        raise GenotypeError(f"{where}: rotation must be an integer number of degrees")
    kids_raw = obj.get("children", [])
    if not isinstance(kids_raw, list):
        raise GenotypeError(f"{where}: 'children' must be a list")
    kids: list[tuple[Face, Node]] = []
    for i, k in enumerate(kids_raw):
        if not isinstance(k, dict) or "face" not in k:
            raise GenotypeError(f"{where}.children[{i}]: each child needs a 'face'")
        try:
            face = Face(k["face"])
        except ValueError:
            raise GenotypeError(
                f"{where}.children[{i}]: unknown face {k['face']!r}; "
                f"use one of {', '.join(f.value for f in Face)}"
            ) from None
        kids.append((face, _node_from_dict(k, f"{where}.{face.value}")))
    try:
        return Node(mtype, rotation, tuple(kids))
    except GenotypeError as exc:
        raise GenotypeError(f"{where}: {exc}") from None


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    # json.loads keeps the last of repeated keys silently; a repeated key is a malformed body.
    obj: dict[str, Any] = {}
    for key, value in pairs:
        if key in obj:
            raise GenotypeError(f"body: key {key!r} appears twice in one JSON object")
        obj[key] = value
    return obj


def _parse_int(token: str) -> int:
    # Python refuses integers of over 4300 digits with a ValueError, and no rotation needs more
    # than 3: refuse long numbers with a message that says so.
    if len(token) > _MAX_NUMBER_CHARS:
        raise GenotypeError(
            f"body: a number of {len(token)} digits; numbers in a body have at most "
            f"{_MAX_NUMBER_CHARS}"
        )
    return int(token)


def _parse_constant(token: str) -> Any:
    raise GenotypeError(f"body: {token} is not valid JSON; rotations are integers")


#: JSON nesting of one body level: the module's object and its "children" list.
_NESTING_PER_LEVEL = 2


def _check_nesting(text: str) -> None:
    """Refuse JSON nested deeper than a body of MAX_INPUT_LEVELS levels, before parsing it.

    Python's JSON parser recurses once per nesting level and fails with RecursionError on deep
    input; this scan is a plain loop over the brackets outside strings.
    """
    limit = _NESTING_PER_LEVEL * MAX_INPUT_LEVELS
    depth = 0
    in_string = escaped = False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > limit:
                raise GenotypeError(
                    f"body: nested deeper than {MAX_INPUT_LEVELS} levels, the most a body read "
                    "from JSON may have"
                )
        elif ch in "]}":
            depth -= 1


def _check_size(obj: Any) -> None:
    """Refuse a parsed body with over MAX_INPUT_MODULES modules (counted without recursion)."""
    count = 0
    stack = [obj]
    while stack:
        node = stack.pop()
        if not isinstance(node, dict):
            continue  # a malformed node: from_dict names it
        count += 1
        if count > MAX_INPUT_MODULES:
            raise GenotypeError(
                f"body: more than {MAX_INPUT_MODULES} modules; bodies read from JSON have at "
                f"most {MAX_INPUT_MODULES} (the limits keep {MAX_PARTS})"
            )
        kids = node.get("children")
        if isinstance(kids, list):
            stack.extend(kids)


@dataclass(frozen=True, slots=True)
class Body:
    """A whole body: the tree below the core.

    Attributes:
        root: the core node.
    """

    root: Node

    def __post_init__(self) -> None:
        if self.root.type is not ModuleType.CORE:
            raise GenotypeError(f"the root of a body must be the core, got {self.root.type.value}")

    # -- construction and codec ----------------------------------------------------------------
    @classmethod
    def core_only(cls) -> Body:
        """The body that is just a core."""
        return cls(Node(ModuleType.CORE))

    @classmethod
    def from_dict(cls, obj: Any) -> Body:
        """Parse the JSON object form; raises :class:`GenotypeError` naming the problem."""
        if isinstance(obj, dict) and "face" in obj:
            raise GenotypeError("body: the root core has no face")
        root = _node_from_dict(obj, "body")
        if root.type is not ModuleType.CORE:
            raise GenotypeError(f"body: the root must be the core, got {root.type.value}")
        return cls(root)

    @classmethod
    def from_json(cls, text: str) -> Body:
        """Parse canonical (or any equivalent) JSON; raises :class:`GenotypeError`.

        The text is checked before it is parsed, without recursion: at most
        :data:`MAX_INPUT_CHARS` characters nested at most as deep as a body of
        :data:`MAX_INPUT_LEVELS` levels; then at most :data:`MAX_INPUT_MODULES` modules.
        """
        if len(text) > MAX_INPUT_CHARS:
            raise GenotypeError(
                f"body: the JSON text has {len(text)} characters; at most {MAX_INPUT_CHARS} "
                "are read"
            )
        _check_nesting(text)
        try:
            obj = json.loads(
                text,
                object_pairs_hook=_unique_keys,
                parse_int=_parse_int,
                parse_constant=_parse_constant,
            )
        except json.JSONDecodeError as exc:
            raise GenotypeError(f"body: not valid JSON ({exc.msg} at line {exc.lineno})") from None
        _check_size(obj)
        return cls.from_dict(obj)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object form: ``{"type": "core", "children": [{"face": ..., ...}]}``."""
        return self.root.to_dict()

    def to_json(self, indent: int | None = None) -> str:
        """Canonical JSON: sorted keys, children in face order; equal bodies give equal strings."""
        if indent is None:
            return json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return json.dumps(self.to_dict(), sort_keys=True, indent=indent)

    @property
    def hash(self) -> str:
        """SHA-256 (hex) of the canonical JSON: a content address for the genotype."""
        return hashlib.sha256(self.to_json().encode()).hexdigest()

    # -- traversal -------------------------------------------------------------------------------
    def bfs(self) -> Iterator[tuple[Path, Node]]:
        """Every ``(path, node)`` in BFS order (children in face order), the core first."""
        queue: deque[tuple[Path, Node]] = deque([((), self.root)])
        while queue:
            path, node = queue.popleft()
            yield path, node
            for face, child in node.children:
                queue.append(((*path, face), child))

    def paths(self) -> list[Path]:
        """Paths of all modules in BFS order."""
        return [p for p, _ in self.bfs()]

    def get(self, path: Path) -> Node:
        """The node at ``path``; raises KeyError if there is none."""
        node = self.root
        for face in path:
            nxt = node.child(face)
            if nxt is None:
                raise KeyError(path)
            node = nxt
        return node

    def replace(self, path: Path, subtree: Node | None) -> Body:
        """A new body with the subtree at ``path`` replaced (None deletes it); path != ()."""
        if not path:
            raise ValueError("the core cannot be replaced")

        def rebuild(node: Node, rest: Path) -> Node:
            face = rest[0]
            if len(rest) == 1:
                return node.with_child(face, subtree)
            child = node.child(face)
            if child is None:
                raise KeyError(path)
            return node.with_child(face, rebuild(child, rest[1:]))

        return Body(rebuild(self.root, path))

    def keep(self, kept: Collection[Path]) -> Body:
        """A new body with only the modules whose paths are in ``kept`` (the core always stays).

        A module not in ``kept`` goes with its whole subtree, whatever ``kept`` says about the
        paths below it. The limits (collision repair, part caps) prune bodies this way.
        """

        def prune(node: Node, path: Path) -> Node:
            kids = tuple(
                (face, prune(child, (*path, face)))
                for face, child in node.children
                if (*path, face) in kept
            )
            return Node(node.type, node.rotation, kids)

        return Body(prune(self.root, ()))

    @property
    def n_modules(self) -> int:
        """Number of modules, the core included."""
        return self.root.size()

    def hinge_paths(self) -> list[Path]:
        """Paths of the hinges in BFS order: the order of brain inputs and outputs (SPEC §3)."""
        return [p for p, n in self.bfs() if n.type is ModuleType.HINGE]

    @property
    def n_hinges(self) -> int:
        return len(self.hinge_paths())

    @property
    def viable(self) -> bool:
        """A body needs at least ``MIN_HINGES`` hinges to learn and be simulated (SPEC §1.2)."""
        return self.n_hinges >= MIN_HINGES

    def signature(self, path: Path) -> Signature:
        """The path signature of the node at ``path``: (face, type, rotation) from the core."""
        sig: list[tuple[str, str, int]] = []
        node = self.root
        for face in path:
            child = node.child(face)
            if child is None:
                raise KeyError(path)
            sig.append((face.value, child.type.value, child.rotation))
            node = child
        return tuple(sig)

    def hinge_signatures(self) -> list[Signature]:
        """Path signatures of the hinges in BFS order."""
        return [self.signature(p) for p in self.hinge_paths()]

    def __str__(self) -> str:
        return self.to_json()
