"""Evolution's "tell": closing a generation, as one pure function (SPEC §7 steps 3–4, §7.1).

When every offspring of generation g has lived, :func:`close_generation` takes the parents
P(g-1), the offspring O(g) and the rest of the run's novelty archive, and returns P(g): the
survivors in rank order with the novelty and combined fitness of every candidate. The driver
only reads the candidates from the store and writes the outcome back.

The selection order (SPEC §7) lives here and in :mod:`lamarckctl.evolve.selection` only:
viable individuals by selection fitness (locomotion, or locomotion × novelty), then non-viable
ones, then failed lifetimes; ties by key. Under the paper's literal rule
(``nonviable = "zero"``) a non-viable body's fitness 0 competes as a number instead.
Tournaments use the same order through :func:`contestant`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from lamarckctl.evolve.novelty import combined_fitness, novelty_scores
from lamarckctl.evolve.selection import Contestant, Key, Standing, select_survivors

__all__ = [
    "NonviableRule",
    "NONVIABLE_RULES",
    "Candidate",
    "SurvivorSettings",
    "Scored",
    "GenerationOutcome",
    "contestant",
    "close_generation",
]

#: How non-viable bodies rank: ``last`` (below every viable body; the default) or ``zero``
#: (their recorded fitness 0 taken as a number, the paper's literal rule).
NonviableRule = Literal["last", "zero"]
NONVIABLE_RULES: tuple[NonviableRule, ...] = ("last", "zero")


@dataclass(frozen=True)
class Candidate:
    """An individual competing for P(g): a parent or an offspring.

    Attributes:
        key: its place in the run.
        standing: viable (learned), non-viable or failed.
        fitness: its locomotion fitness; 0 for a non-viable body; ignored when failed.
        descriptors: its morphological descriptor vector (SPEC §8).
        kept: a parent's scores of the generation it was selected in (novelty, combined);
            under ``scope = "offspring"`` it keeps them instead of being scored again.
    """

    key: Key
    standing: Standing
    fitness: float | None
    descriptors: tuple[float, ...]
    kept: tuple[float, float | None] | None = None


@dataclass(frozen=True)
class SurvivorSettings:
    """What closing a generation needs to know of the experiment and the condition.

    Attributes:
        mu: survivors per generation.
        novelty: whether selection uses locomotion × novelty (the condition's objective).
        k: nearest other archive entries averaged for novelty.
        nonviable: how non-viable bodies rank (:data:`NONVIABLE_RULES`).
        scope: ``all`` (every candidate scored every generation, SPEC §7 step 3) or
            ``offspring`` (only O(g) is scored; parents keep their scores, SPEC §12.1).
        archive: how novelty reads the archive (``novelty.archive``: entries or distinct).
    """

    mu: int
    novelty: bool
    k: int = 1
    nonviable: NonviableRule = "last"
    scope: Literal["all", "offspring"] = "all"
    archive: Literal["entries", "distinct"] = "entries"

    def __post_init__(self) -> None:
        if self.nonviable not in NONVIABLE_RULES:
            raise ValueError(
                f"nonviable must be one of {', '.join(NONVIABLE_RULES)}, got {self.nonviable!r}"
            )


@dataclass(frozen=True)
class Scored:
    """One candidate's scores at this generation.

    Attributes:
        key: the candidate.
        novelty: its novelty against the archive including O(g).
        combined: locomotion × novelty when the condition selects on it and the candidate has
            a fitness; else None.
    """

    key: Key
    novelty: float
    combined: float | None


@dataclass(frozen=True)
class GenerationOutcome:
    """P(g) and the scores behind it.

    Attributes:
        survivors: P(g) in rank order (index 0 = rank 0, the best).
        scores: every candidate's scores, parents first then offspring, in the given order.
    """

    survivors: tuple[Scored, ...]
    scores: tuple[Scored, ...]


def _locomotion(standing: Standing, fitness: float | None) -> float:
    if standing is Standing.FAILED or fitness is None:
        return -math.inf
    return float(fitness)


def contestant(
    key: Key,
    standing: Standing,
    fitness: float | None,
    combined: float | None,
    settings: SurvivorSettings,
) -> Contestant:
    """The contestant that ranks an individual under the experiment's rule.

    Args:
        key: its place in the run.
        standing: viable, non-viable or failed.
        fitness: its locomotion fitness (0 for a non-viable body; None when failed).
        combined: its combined fitness at the generation it is ranked in (novelty runs).
        settings: the condition's objective and the non-viable rule.

    Returns:
        A contestant whose :func:`~lamarckctl.evolve.selection.rank_key` realises SPEC §7's
        order: under ``nonviable = "zero"`` a non-viable body stands with the viable ones.
    """
    loc = _locomotion(standing, fitness)
    if standing is Standing.FAILED:
        return Contestant(key, -math.inf, Standing.FAILED)
    value = combined if settings.novelty and combined is not None else loc
    if standing is Standing.NONVIABLE and settings.nonviable == "zero":
        standing = Standing.VIABLE
    return Contestant(key, float(value), standing)


def _kept(parent: Candidate) -> Scored:
    """A parent's scores when only offspring are scored: those it was selected with."""
    if parent.kept is None:
        raise ValueError(f"parent {parent.key} has no kept scores; scope 'offspring' needs them")
    novelty, combined = parent.kept
    return Scored(parent.key, float(novelty), combined)


def close_generation(
    parents: Sequence[Candidate],
    offspring: Sequence[Candidate],
    others: np.ndarray,
    settings: SurvivorSettings,
) -> GenerationOutcome:
    """Score P(g-1) ∪ O(g) against the archive and select P(g) (SPEC §7 steps 3–4).

    Novelty is recomputed for every candidate, parents included, against the run's whole
    archive: every individual evaluated before this generation (the parents among them) plus
    O(g). A candidate's own entry is never its neighbour, so an exact clone of another entry
    scores 0. Under ``scope = "offspring"`` only O(g) is scored and every parent keeps the
    scores it was selected with (``Candidate.kept``: its birth scores, carried from
    generation to generation).

    Args:
        parents: P(g-1) (empty for generation 0); each is already in the archive.
        offspring: O(g), joining the archive now.
        others: descriptor vectors (m, d) of the archive's entries that are not candidates
            (individuals evaluated earlier that did not survive); m may be 0.
        settings: mu, the objective, novelty's k and the non-viable rule.

    Returns:
        The survivors in rank order and every candidate's scores.
    """
    candidates = list(parents) + list(offspring)
    keys = [c.key for c in candidates]
    if len(set(keys)) != len(keys):
        raise ValueError("an individual appears twice among the candidates")
    if not candidates:
        return GenerationOutcome((), ())
    dims = len(candidates[0].descriptors)
    rest = np.asarray(others, dtype=float).reshape(-1, dims)
    archive = np.vstack([rest, np.array([c.descriptors for c in candidates], dtype=float)])
    rows = range(len(rest), len(archive))
    novelty = novelty_scores(archive, list(rows), settings.k, settings.archive)
    loc = np.array([_locomotion(c.standing, c.fitness) for c in candidates])
    combined = combined_fitness(loc, novelty)
    scores = tuple(
        _kept(c)
        if settings.scope == "offspring" and i < len(parents)
        else Scored(
            c.key,
            float(novelty[i]),
            float(combined[i]) if settings.novelty and math.isfinite(combined[i]) else None,
        )
        for i, c in enumerate(candidates)
    )
    contestants = [
        contestant(c.key, c.standing, c.fitness, s.combined, settings)
        for c, s in zip(candidates, scores, strict=True)
    ]
    by_key = {s.key: s for s in scores}
    ranked = select_survivors(contestants, settings.mu)
    return GenerationOutcome(tuple(by_key[c.key] for c in ranked), scores)
