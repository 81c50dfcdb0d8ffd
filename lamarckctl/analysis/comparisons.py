"""The paper's statistical comparisons (SPEC §9, paper §IV–V), computed from tidy data.

- Welch's t-test between two conditions on a per-run final-generation metric.
- Mann–Whitney U on initial fitness between two *groups* of offspring: a condition, optionally
  restricted to the "more similar" or "less similar" half, split at the median donor–offspring
  descriptor distance of all analysed offspring of the experiment (all conditions pooled).
- The capped comparison: offspring of a pure-locomotion condition whose locomotion fitness
  exceeds the maximum of the matching novelty condition's offspring are dropped, then initial
  fitness is compared.
- The summary: all of the above as the paper reports them.

Everything here is pure: it reads an :class:`~lamarckctl.analysis.tidy.AnalysisData`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lamarckctl.analysis.conditions import CONDITIONS, INHERITANCES, Condition, parse_condition
from lamarckctl.analysis.stats import (
    MannWhitneyResult,
    WelchResult,
    cap_mask,
    mann_whitney,
    median_split,
    welch,
)
from lamarckctl.analysis.tidy import AnalysisData
from lamarckctl.errors import ConfigError

__all__ = [
    "METRICS",
    "SIMILARITY",
    "Group",
    "parse_group",
    "WelchComparison",
    "MannWhitneyComparison",
    "CappedComparison",
    "final_values",
    "welch_test",
    "PAPER_WELCH",
    "paper_welch",
    "similarity_median",
    "initial_fitness",
    "mann_whitney_test",
    "PAPER_SIMILARITY",
    "paper_similarity",
    "capped_values",
    "capped_test",
    "paper_capped",
]

#: CLI metric name → :class:`~lamarckctl.analysis.tidy.RunSeries` attribute.
METRICS: dict[str, str] = {
    "final-mean-fitness": "final_mean_fitness",
    "final-max-fitness": "final_max_fitness",
}

#: Similarity groups: all offspring, distance ≤ median, distance > median.
SIMILARITY: tuple[str, ...] = ("all", "more", "less")
_SIMILARITY_TITLE = {"all": "", "more": "more similar", "less": "less similar"}


@dataclass(frozen=True)
class Group:
    """Offspring of one condition, optionally only one similarity half.

    Attributes:
        condition: the condition.
        similarity: ``all``, ``more`` (distance ≤ median) or ``less`` (distance > median).
    """

    condition: Condition
    similarity: str = "all"

    def __post_init__(self) -> None:
        if self.similarity not in SIMILARITY:
            raise ConfigError(
                f"similarity {self.similarity!r} is unknown; use one of {', '.join(SIMILARITY)}"
            )

    @property
    def label(self) -> str:
        """The CLI spelling, e.g. ``lamarck,no-novelty:more``."""
        suffix = "" if self.similarity == "all" else f":{self.similarity}"
        return self.condition.label + suffix

    @property
    def title(self) -> str:
        """A human title, e.g. ``lamarck,no-novelty, more similar``."""
        extra = _SIMILARITY_TITLE[self.similarity]
        return f"{self.condition.label}, {extra}" if extra else self.condition.label


def parse_group(text: str, option: str = "group") -> Group:
    """Parse ``CONDITION[:more|:less|:all]``, e.g. ``darwin,novelty:less``.

    Raises:
        ConfigError: unknown condition or similarity; the message lists the valid spellings.
    """
    cond_text, _, sim = text.partition(":")
    condition = parse_condition(cond_text, option)
    sim = sim.strip().lower() or "all"
    if sim not in SIMILARITY:
        raise ConfigError(
            f"{option} {text!r} has similarity {sim!r}; append :more, :less or nothing"
        )
    return Group(condition, sim)


# -- Welch ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WelchComparison:
    """Welch's t-test of a per-run metric between two conditions."""

    a: Condition
    b: Condition
    metric: str
    result: WelchResult


def final_values(data: AnalysisData, condition: Condition, metric: str) -> np.ndarray:
    """Per-run values of ``metric`` (a key of :data:`METRICS`) for the condition's runs."""
    if metric not in METRICS:
        raise ConfigError(f"metric {metric!r} is unknown; use one of {', '.join(METRICS)}")
    values = getattr(data.series[condition], METRICS[metric])
    return np.asarray(values, dtype=float)[np.isfinite(values)]


def welch_test(
    data: AnalysisData, a: Condition, b: Condition, metric: str = "final-mean-fitness"
) -> WelchComparison:
    """Welch's two-sided t-test of ``metric`` between the runs of ``a`` and of ``b``."""
    return WelchComparison(
        a, b, metric, welch(final_values(data, a, metric), final_values(data, b, metric))
    )


_D, _DN, _L, _LN = CONDITIONS
#: The paper's four Welch tests (§V): Lamarck vs Darwin without and with novelty, then pure vs
#: novelty within each inheritance (a positive t means the first condition is fitter).
PAPER_WELCH: tuple[tuple[Condition, Condition], ...] = ((_L, _D), (_LN, _DN), (_L, _LN), (_D, _DN))


def paper_welch(
    data: AnalysisData, metric: str = "final-mean-fitness"
) -> tuple[WelchComparison, ...]:
    """The four Welch tests of :data:`PAPER_WELCH`."""
    return tuple(welch_test(data, a, b, metric) for a, b in PAPER_WELCH)


# -- Mann–Whitney on initial fitness --------------------------------------------------------------
@dataclass(frozen=True)
class MannWhitneyComparison:
    """Mann–Whitney U on initial fitness between two groups of offspring.

    Attributes:
        a: the first group.
        b: the second group.
        median_distance: the similarity split point used (None when no offspring exist).
        result: the test.
    """

    a: Group
    b: Group
    median_distance: float | None
    result: MannWhitneyResult


def similarity_median(data: AnalysisData) -> float | None:
    """The median donor–offspring descriptor distance of all analysed offspring (pooled)."""
    if len(data.offspring) == 0:
        return None
    return median_split(data.offspring.distance)[0]


def _group_mask(data: AnalysisData, group: Group, median: float | None) -> np.ndarray:
    off = data.offspring
    mask = off.condition == CONDITIONS.index(group.condition)
    if group.similarity == "all" or median is None:
        return mask
    more = off.distance <= median  # ties with the median count as "more similar"
    return mask & (more if group.similarity == "more" else ~more)


def initial_fitness(data: AnalysisData, group: Group) -> np.ndarray:
    """Initial fitness of the offspring in ``group``."""
    return data.offspring.initial_fitness[_group_mask(data, group, similarity_median(data))]


def mann_whitney_test(data: AnalysisData, a: Group, b: Group) -> MannWhitneyComparison:
    """Two-sided Mann–Whitney U on the initial fitness of groups ``a`` and ``b``."""
    median = similarity_median(data)
    off = data.offspring
    xa = off.initial_fitness[_group_mask(data, a, median)]
    xb = off.initial_fitness[_group_mask(data, b, median)]
    return MannWhitneyComparison(a, b, median, mann_whitney(xa, xb))


def _paper_similarity_pairs() -> tuple[tuple[Group, Group], ...]:
    within = [(Group(c, "more"), Group(c, "less")) for c in CONDITIONS]
    across = [
        (Group(Condition(inh, False), sim), Group(Condition(inh, True), sim))
        for inh in INHERITANCES
        for sim in ("more", "less")
    ]
    return tuple(within + across)


#: The paper's similarity tests (Fig. 4): more vs less similar within each condition, then pure
#: vs novelty within each inheritance and similarity half.
PAPER_SIMILARITY: tuple[tuple[Group, Group], ...] = _paper_similarity_pairs()


def paper_similarity(data: AnalysisData) -> tuple[MannWhitneyComparison, ...]:
    """The Mann–Whitney tests of :data:`PAPER_SIMILARITY`."""
    return tuple(mann_whitney_test(data, a, b) for a, b in PAPER_SIMILARITY)


# -- the capped comparison ------------------------------------------------------------------------
@dataclass(frozen=True)
class CappedComparison:
    """Initial fitness of a pure condition, capped, against its novelty condition (Fig. 5).

    Attributes:
        pure: the pure-locomotion condition (a).
        novelty: the matching novelty condition (b).
        cap: the maximum locomotion fitness of ``novelty``'s offspring, None without offspring.
        n_dropped: offspring of ``pure`` dropped because their fitness exceeds the cap.
        result: Mann–Whitney U of the kept ``pure`` offspring against ``novelty``'s offspring.
    """

    pure: Condition
    novelty: Condition
    cap: float | None
    n_dropped: int
    result: MannWhitneyResult


def capped_values(
    data: AnalysisData, inheritance: str
) -> tuple[np.ndarray, np.ndarray, float | None]:
    """(kept pure initial fitness, novelty initial fitness, cap) for one inheritance."""
    pure_off = data.offspring.of(Condition(inheritance, False))
    nov_off = data.offspring.of(Condition(inheritance, True))
    if len(nov_off) == 0:
        return pure_off.initial_fitness, nov_off.initial_fitness, None
    cap = float(np.max(nov_off.fitness))
    keep = cap_mask(pure_off.fitness, cap)
    return pure_off.initial_fitness[keep], nov_off.initial_fitness, cap


def capped_test(data: AnalysisData, inheritance: str) -> CappedComparison:
    """The capped comparison for ``inheritance`` (``darwin`` or ``lamarck``)."""
    pure, nov = Condition(inheritance, False), Condition(inheritance, True)
    kept, other, cap = capped_values(data, inheritance)
    n_pure = len(data.offspring.of(pure))
    if cap is None:
        result = MannWhitneyResult(
            n_pure, 0, None, None, None, None, None, f"{nov.label} has no offspring to cap at"
        )
        return CappedComparison(pure, nov, None, 0, result)
    return CappedComparison(pure, nov, cap, n_pure - kept.size, mann_whitney(kept, other))


def paper_capped(data: AnalysisData) -> tuple[CappedComparison, ...]:
    """The capped comparison for Darwinian and Lamarckian inheritance."""
    return tuple(capped_test(data, inh) for inh in INHERITANCES)
