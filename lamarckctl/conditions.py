"""The conditions: the paper's 2×2 design, the inheritance modes beyond it, and their spellings.

A condition is (inheritance, novelty): how an offspring's lifetime search starts, and whether
selection uses the combined locomotion × novelty fitness. The paper's inheritances are
``darwin`` and ``lamarck`` (SPEC §6); the modes beyond it (``lamarck-mean``, ``lamarck-best``,
``lamarck-gated``, ``lamarck-scaled``; docs/inheritance.md) ask which part of the learned state
matters and whether similarity-aware transfer helps. On the command line a condition is written
``INHERITANCE,NOVELTY`` with NOVELTY ``novelty`` or ``no-novelty``, e.g. ``lamarck,no-novelty``.

Sets of conditions (``run --conditions``, ``plot --conditions``) are named ``all`` (the paper's
four: its two inheritances × both objectives), ``modes`` (the modes beyond the paper × both
objectives) and ``every`` (every inheritance × both objectives); ``SET,novelty`` or
``SET,no-novelty`` keeps one objective, e.g. ``modes,novelty``.

A neutral module (like :mod:`lamarckctl.errors`): the config, the run driver, evolution and the
analysis all name conditions, and none of them should import another's package for it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from lamarckctl.errors import ConfigError

__all__ = [
    "Condition",
    "CONDITIONS",
    "ALL_CONDITIONS",
    "INHERITANCES",
    "PAPER_INHERITANCES",
    "MODE_INHERITANCES",
    "CONDITION_SETS",
    "parse_condition",
    "parse_conditions",
]

#: The paper's inheritances (SPEC §6).
PAPER_INHERITANCES: tuple[str, ...] = ("darwin", "lamarck")
#: The inheritance modes beyond the paper (docs/inheritance.md), in figure order.
MODE_INHERITANCES: tuple[str, ...] = (
    "lamarck-mean",
    "lamarck-best",
    "lamarck-gated",
    "lamarck-scaled",
)
#: Every inheritance, the paper's first: the one list for the whole package (store included).
INHERITANCES: tuple[str, ...] = PAPER_INHERITANCES + MODE_INHERITANCES

_TITLES = {
    "darwin": "Darwinian",
    "lamarck": "Lamarckian",
    "lamarck-mean": "Lamarckian mean (C = I)",
    "lamarck-best": "Lamarckian best parameters",
    "lamarck-gated": "Lamarckian gated",
    "lamarck-scaled": "Lamarckian scaled",
}


@dataclass(frozen=True, order=True)
class Condition:
    """One experimental condition.

    Attributes:
        inheritance: one of :data:`INHERITANCES`.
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
        name = _TITLES[self.inheritance]
        return f"{name} + novelty" if self.novelty else f"{name}, locomotion only"

    @property
    def in_paper(self) -> bool:
        """Whether the condition is one of the paper's four."""
        return self.inheritance in PAPER_INHERITANCES

    def with_novelty(self, novelty: bool) -> Condition:
        """The condition with the same inheritance and the given objective."""
        return Condition(self.inheritance, novelty)

    def __str__(self) -> str:
        return self.label


def _both(inheritances: Iterable[str]) -> tuple[Condition, ...]:
    return tuple(Condition(i, nov) for i in inheritances for nov in (False, True))


#: The paper's four conditions in the order figures and tables use.
CONDITIONS: tuple[Condition, ...] = _both(PAPER_INHERITANCES)
#: Every condition, the paper's four first, then the modes beyond it (figure and table order).
ALL_CONDITIONS: tuple[Condition, ...] = _both(INHERITANCES)
#: Named sets of conditions (``--conditions all``): set name → its inheritances.
CONDITION_SETS: dict[str, tuple[str, ...]] = {
    "all": PAPER_INHERITANCES,
    "modes": MODE_INHERITANCES,
    "every": INHERITANCES,
}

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
    raise ConfigError(
        f"{option} {text!r} is not a condition; use one of: {valid}, or INHERITANCE,NOVELTY "
        f"with an inheritance of {', '.join(MODE_INHERITANCES)}"
    )


def parse_conditions(texts: Iterable[str], option: str = "--conditions") -> list[Condition]:
    """Parse conditions and named sets of them, in the order given, each condition once.

    Args:
        texts: each a condition (``lamarck,no-novelty``), a set name of :data:`CONDITION_SETS`
            (``all``: the paper's four; ``modes``; ``every``), or a set with one objective
            (``modes,novelty``).
        option: the option name to mention in the error message.

    Raises:
        ConfigError: a text that names no condition or set.
    """
    out: list[Condition] = []
    for text in texts:
        name, *objective = [p.strip().lower() for p in text.split(",")]
        if name in CONDITION_SETS:
            if objective not in ([], ["novelty"], ["no-novelty"]):
                raise ConfigError(
                    f"{option} {text!r} is not a set of conditions; use {name}, "
                    f"{name},novelty or {name},no-novelty"
                )
            chosen = [
                c
                for c in _both(CONDITION_SETS[name])
                if not objective or c.novelty == _NOVELTY_WORDS[objective[0]]
            ]
        else:
            chosen = [parse_condition(text, option)]
        out.extend(c for c in chosen if c not in out)
    return out
