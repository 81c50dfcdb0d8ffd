"""The reference bodies shipped with the package: ``gecko``, ``spider`` and ``snake``.

They are stored as canonical JSON under ``lamarckctl/body/examples/`` and are within the limits
and collision-free. Their shapes are drawn in ``docs/bodies.md``.

* ``gecko``: a core with two front legs (hinge + brick on LEFT and RIGHT) and a spine out of the
  BACK (hinge, brick, hinge, brick) whose last brick carries two rear legs: 13 modules, 6 hinges.
* ``spider``: four legs, one per core face, each hinge, brick, hinge, brick: 17 modules,
  8 hinges.
* ``snake``: a chain of 8 hinges out of the core's FRONT, each rolled 90° from the one before so
  the joint axes alternate between vertical and horizontal: 9 modules, 8 hinges.
"""

from __future__ import annotations

from functools import cache
from importlib import resources

from lamarckctl.body.tree import Body
from lamarckctl.errors import ConfigError

__all__ = ["EXAMPLE_NAMES", "example"]

#: The names of the reference bodies.
EXAMPLE_NAMES: tuple[str, ...] = ("gecko", "spider", "snake")


@cache
def _load(name: str) -> Body:
    # Package data, not user I/O: the file ships inside the package and never changes.
    text = resources.files("lamarckctl.body").joinpath("examples", f"{name}.json").read_text()
    return Body.from_json(text)


def example(name: str) -> Body:
    """The reference body called ``name``.

    Args:
        name: one of :data:`EXAMPLE_NAMES`.

    Returns:
        The body (an immutable value; the same object on every call).

    Raises:
        ConfigError: ``name`` is not a reference body.
    """
    if name not in EXAMPLE_NAMES:
        raise ConfigError(f"unknown example body {name!r}; use one of {', '.join(EXAMPLE_NAMES)}")
    return _load(name)
