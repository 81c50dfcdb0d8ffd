"""How an individual's body came to be, and the part each parent played (SPEC §1.4).

A neutral module (like :mod:`lamarckctl.conditions`): evolution plans individuals with these
values and the store records them; neither imports the other's package for them.
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Origin", "Role"]


class Origin(StrEnum):
    """How an individual's body came to be."""

    INIT = "init"
    MUTATION = "mutation"
    CROSSOVER = "crossover"


class Role(StrEnum):
    """The part a parent played in making a child (crossover: A gives the trunk, B the branch)."""

    MUTATION = "mutation"
    CROSSOVER_A = "crossover_a"
    CROSSOVER_B = "crossover_b"
