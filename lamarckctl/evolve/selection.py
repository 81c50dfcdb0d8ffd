"""Parent selection by tournament and (mu + lambda) survivor selection (SPEC §7).

Both orderings use the same total order. First the individual's *standing*: viable bodies,
then non-viable ones, then failed lifetimes (SPEC §1.2, §7 step 4). Within a standing, higher
selection fitness first, ties broken by the lower individual key — the individual's place in its
run, (birth generation, slot). The key is derived from the seed alone, so selection never
depends on scheduling, on the number of workers or on the order in which results reached the
store.

Under the paper's literal rule (``evolution.nonviable = "zero"``) a non-viable body competes as
a viable one with fitness 0; :func:`lamarckctl.evolve.generation.contestant` builds contestants
under either rule, so this module only ever sorts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import numpy as np

__all__ = [
    "Key",
    "Standing",
    "Contestant",
    "rank_key",
    "tournament",
    "tournaments",
    "select_survivors",
]


class Key(NamedTuple):
    """An individual's place in its run: the generation it was born in and its slot there.

    Slots are 0..mu-1 in the initial population and 0..lambda-1 among a generation's offspring
    (mutation offspring first, then crossover offspring). Keys stand in for SPEC §7's "lower
    individual id" in ties: store ids follow the order in which lifetimes finished, which
    depends on the workers, while keys follow birth order alone (SPEC §11).
    """

    generation: int
    slot: int

    def __str__(self) -> str:
        return f"g{self.generation}s{self.slot}"


class Standing(IntEnum):
    """Where an individual stands before fitness is compared: lower values rank first.

    ``VIABLE``: learned and evaluated; ``NONVIABLE``: too few hinges, never simulated (its
    recorded fitness is 0); ``FAILED``: its lifetime broke and it has no fitness.
    """

    VIABLE = 0
    NONVIABLE = 1
    FAILED = 2


@dataclass(frozen=True)
class Contestant:
    """An individual as selection sees it.

    Attributes:
        key: its place in the run.
        fitness: its selection fitness: locomotion fitness, or locomotion × novelty when the
            run selects on novelty; ``-inf`` for an individual whose lifetime failed.
        standing: the tier it is ranked in before fitness is compared.
    """

    key: Key
    fitness: float
    standing: Standing = Standing.VIABLE

    def __post_init__(self) -> None:
        if math.isnan(self.fitness):
            raise ValueError(f"selection fitness of {self.key} is NaN; record it as failed")


def rank_key(c: Contestant) -> tuple[int, float, Key]:
    """Sort key of the selection order: standing, then best fitness, then the lower key."""
    return (int(c.standing), -c.fitness, c.key)


def tournament(
    contestants: Sequence[Contestant], size: int, rng: np.random.Generator
) -> Contestant:
    """One tournament: ``size`` distinct contestants drawn uniformly, the best wins.

    Args:
        contestants: the population to draw from (at least ``size``).
        size: contestants per tournament.
        rng: the random generator (one draw of ``size`` indices).

    Returns:
        The winner.
    """
    if not 0 < size <= len(contestants):
        raise ValueError(f"tournament size {size} does not fit {len(contestants)} contestants")
    drawn = rng.choice(len(contestants), size=size, replace=False)
    return min((contestants[int(i)] for i in drawn), key=rank_key)


def tournaments(
    contestants: Sequence[Contestant], n: int, size: int, rng: np.random.Generator
) -> list[Contestant]:
    """``n`` independent tournaments, in order.

    Within a tournament the contestants are distinct; across tournaments they are drawn with
    replacement, so one individual can win several (SPEC §7).
    """
    return [tournament(contestants, size, rng) for _ in range(n)]


def select_survivors(candidates: Sequence[Contestant], mu: int) -> list[Contestant]:
    """The ``mu`` best of P(g-1) ∪ O(g), best first (SPEC §7 step 4).

    Args:
        candidates: parents and offspring with their selection fitness of this generation.
        mu: how many survive.

    Returns:
        The survivors in rank order (index 0 = rank 0, the best).
    """
    if mu < 1:
        raise ValueError(f"mu must be at least 1, got {mu}")
    keys = [c.key for c in candidates]
    if len(set(keys)) != len(keys):
        raise ValueError("an individual appears twice among the candidates")
    return sorted(candidates, key=rank_key)[:mu]
