"""The four conditions of the paper's 2×2 design and how the CLI spells them.

A condition is (inheritance, novelty): inheritance ``darwin`` or ``lamarck``, and whether
selection uses the combined locomotion × novelty fitness. On the command line a condition is
written ``INHERITANCE,NOVELTY`` with NOVELTY ``novelty`` or ``no-novelty``, e.g.
``lamarck,no-novelty``.

A neutral module (like :mod:`lamarckctl.errors`): the config, the run driver, evolution and the
analysis all name conditions, and none of them should import another's package for it.
"""

from __future__ import annotations

from dataclasses import dataclass

from lamarckctl.errors import ConfigError

__all__ = ["Condition", "CONDITIONS", "INHERITANCES", "parse_condition"]

INHERITANCES: tuple[str, ...] = ("darwin", "lamarck")


@dataclass(frozen=True, order=True)
class Condition:
    """One experimental condition.

    Attributes:
        inheritance: ``darwin`` or ``lamarck``.
        novelty: True when selection uses combined fitness (locomotion × novelty).
    """

    inheritance: str
    novelty: bool

    def __post_init__(self) -> None:
        if self.inheritance not in INHERITANCES:
            raise ConfigError(
                f"inheritance {self.inheritance!r} is unknown; use one of {', '.join(INHERITANCES)}"
            )

    @property
    def label(self) -> str:
        """The CLI spelling, e.g. ``lamarck,no-novelty``."""
        return f"{self.inheritance},{'novelty' if self.novelty else 'no-novelty'}"

    @property
    def title(self) -> str:
        """A human title for figures, e.g. ``Lamarckian + novelty``."""
        name = "Lamarckian" if self.inheritance == "lamarck" else "Darwinian"
        return f"{name} + novelty" if self.novelty else f"{name}, locomotion only"

    def with_novelty(self, novelty: bool) -> Condition:
        """The condition with the same inheritance and the given objective."""
        return Condition(self.inheritance, novelty)

    def __str__(self) -> str:
        return self.label


#: The four conditions in the order figures and tables use.
CONDITIONS: tuple[Condition, ...] = (
    Condition("darwin", False),
    Condition("darwin", True),
    Condition("lamarck", False),
    Condition("lamarck", True),
)

_NOVELTY_WORDS = {"novelty": True, "no-novelty": False}


def parse_condition(text: str, option: str = "condition") -> Condition:
    """Parse the CLI spelling of a condition.

    Args:
        text: e.g. ``lamarck,no-novelty`` (case and spaces around the comma are ignored).
        option: the option name to mention in the error message.

    Raises:
        ConfigError: the text names no known condition; the message lists the valid ones.
    """
    parts = [p.strip().lower() for p in text.split(",")]
    if len(parts) == 2 and parts[0] in INHERITANCES and parts[1] in _NOVELTY_WORDS:
        return Condition(parts[0], _NOVELTY_WORDS[parts[1]])
    valid = ", ".join(c.label for c in CONDITIONS)
    raise ConfigError(f"{option} {text!r} is not a condition; use one of: {valid}")
