"""The paper's statistical comparisons (SPEC §9, paper §IV–V), computed from tidy data.

- Welch's t-test between two conditions on a per-run final-generation metric.
- Mann–Whitney U on initial fitness between two *groups* of offspring: a condition, optionally
  restricted to the "more similar" or "less similar" half, split at the median donor–offspring
  descriptor distance of all analysed offspring of the paper's four conditions (pooled; of every
  analysed offspring when those have none), so runs of the modes beyond the paper added to an
  experiment leave the paper's tests as they were.
- The capped comparison: offspring of a pure-locomotion condition whose locomotion fitness
  exceeds the maximum of the matching novelty condition's offspring are dropped, then initial
  fitness is compared.
- Paired tests over seeds (not in the paper): runs of two conditions with the same seed share
  their initial population and random streams, so the paired t-test and the Wilcoxon
  signed-rank test compare the per-seed differences.
- The modes beyond the paper (:func:`mode_pairs`): each mode condition shown against ``lamarck``
  with the same objective, and a mode's pure condition against its novelty one.
- Across experiments: :func:`welch_test`, :func:`paired_test` and :func:`mann_whitney_test`
  take the second group from another experiment's data when given ``other`` (a condition of
  experiment A against one of experiment B); the similarity split is then pooled over both.

Every comparison carries its effect sizes with 95 % confidence intervals (:mod:`.effects`).

Everything here is pure: it reads an :class:`~lamarckctl.analysis.tidy.AnalysisData`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lamarckctl.analysis.effects import (
    Effect,
    cohens_dz,
    hedges_g,
    mean_difference,
    paired_mean_difference,
    rank_biserial,
    rank_biserial_paired,
)
from lamarckctl.analysis.paired import PairedTResult, WilcoxonResult, paired_t, wilcoxon
from lamarckctl.analysis.stats import (
    MannWhitneyResult,
    WelchResult,
    cap_mask,
    mann_whitney,
    median_split,
    welch,
)
from lamarckctl.analysis.tidy import AnalysisData
from lamarckctl.conditions import (
    ALL_CONDITIONS,
    CONDITIONS,
    PAPER_INHERITANCES,
    Condition,
    parse_condition,
)
from lamarckctl.errors import ConfigError
from lamarckctl.wording import count

__all__ = [
    "METRICS",
    "SIMILARITY",
    "Group",
    "parse_group",
    "WelchComparison",
    "MannWhitneyComparison",
    "CappedComparison",
    "PairedComparison",
    "final_values",
    "welch_test",
    "PAPER_WELCH",
    "paper_welch",
    "mode_pairs",
    "mode_welch",
    "mode_paired",
    "mode_initial",
    "seed_values",
    "paired_test",
    "paper_paired",
    "similarity_median",
    "group_mask",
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
    """Welch's t-test of a per-run metric between two conditions.

    Attributes:
        a: the first condition.
        b: the second condition.
        metric: the per-run value compared (a key of :data:`METRICS`).
        result: the test.
        difference: mean_a − mean_b with Welch's 95 % interval.
        effect: Hedges' g with the noncentral-t 95 % interval of δ.
    """

    a: Condition
    b: Condition
    metric: str
    result: WelchResult
    difference: Effect
    effect: Effect


def final_values(data: AnalysisData, condition: Condition, metric: str) -> np.ndarray:
    """Per-run values of ``metric`` (a key of :data:`METRICS`) for the condition's runs."""
    if metric not in METRICS:
        raise ConfigError(f"metric {metric!r} is unknown; use one of {', '.join(METRICS)}")
    values = getattr(data.series[condition], METRICS[metric])
    return np.asarray(values, dtype=float)[np.isfinite(values)]


def welch_test(
    data: AnalysisData,
    a: Condition,
    b: Condition,
    metric: str = "final-mean-fitness",
    other: AnalysisData | None = None,
) -> WelchComparison:
    """Welch's two-sided t-test of ``metric`` between the runs of ``a`` and of ``b``.

    ``b``'s runs come from ``other`` when it is given (another experiment), else from ``data``.
    """
    xa, xb = final_values(data, a, metric), final_values(other or data, b, metric)
    return WelchComparison(a, b, metric, welch(xa, xb), mean_difference(xa, xb), hedges_g(xa, xb))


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
        effect: the rank-biserial correlation with its Fisher-z 95 % interval.
    """

    a: Group
    b: Group
    median_distance: float | None
    result: MannWhitneyResult
    effect: Effect


def similarity_median(data: AnalysisData, *more: AnalysisData) -> float | None:
    """The median donor–offspring descriptor distance of the analysed offspring (pooled).

    Pooled over the paper's four conditions, as the paper did; over every condition when those
    have no offspring (an experiment of the modes beyond the paper alone). With ``more`` data
    (other experiments), pooled over all of them.
    """
    paper_index = [ALL_CONDITIONS.index(c) for c in CONDITIONS]
    offspring = [d.offspring for d in (data, *more)]
    distance = np.concatenate([o.distance for o in offspring])
    if distance.size == 0:
        return None
    paper = np.concatenate([np.isin(o.condition, paper_index) for o in offspring])
    return median_split(distance[paper] if paper.any() else distance)[0]


def group_mask(data: AnalysisData, group: Group, median: float | None) -> np.ndarray:
    """Which analysed offspring of ``data`` are in ``group`` (halves split at ``median``)."""
    off = data.offspring
    mask = off.condition == ALL_CONDITIONS.index(group.condition)
    if group.similarity == "all" or median is None:
        return mask
    more = off.distance <= median  # ties with the median count as "more similar"
    return mask & (more if group.similarity == "more" else ~more)


def initial_fitness(data: AnalysisData, group: Group) -> np.ndarray:
    """Initial fitness of the offspring in ``group``."""
    return data.offspring.initial_fitness[group_mask(data, group, similarity_median(data))]


def mann_whitney_test(
    data: AnalysisData, a: Group, b: Group, other: AnalysisData | None = None
) -> MannWhitneyComparison:
    """Two-sided Mann–Whitney U on the initial fitness of groups ``a`` and ``b``.

    ``b``'s offspring come from ``other`` when it is given (another experiment), and the
    similarity split is the median of both experiments' offspring pooled.
    """
    median = similarity_median(data) if other is None else similarity_median(data, other)
    data_b = other or data
    xa = data.offspring.initial_fitness[group_mask(data, a, median)]
    xb = data_b.offspring.initial_fitness[group_mask(data_b, b, median)]
    result = mann_whitney(xa, xb)
    return MannWhitneyComparison(a, b, median, result, _rank_effect(result))


def _rank_effect(result: MannWhitneyResult) -> Effect:
    if result.u is None:
        return Effect("rank-biserial", None, None, None, reason=result.reason)
    return rank_biserial(result.u, result.n_a, result.n_b)


def _paper_similarity_pairs() -> tuple[tuple[Group, Group], ...]:
    within = [(Group(c, "more"), Group(c, "less")) for c in CONDITIONS]
    across = [
        (Group(Condition(inh, False), sim), Group(Condition(inh, True), sim))
        for inh in PAPER_INHERITANCES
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
        effect: the rank-biserial correlation with its Fisher-z 95 % interval.
    """

    pure: Condition
    novelty: Condition
    cap: float | None
    n_dropped: int
    result: MannWhitneyResult
    effect: Effect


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
    """The capped comparison for ``inheritance`` (any of them; the paper's: darwin, lamarck)."""
    pure, nov = Condition(inheritance, False), Condition(inheritance, True)
    kept, other, cap = capped_values(data, inheritance)
    n_pure = len(data.offspring.of(pure))
    if cap is None:
        result = MannWhitneyResult(
            n_pure, 0, None, None, None, None, None, f"{nov.label} has no offspring to cap at"
        )
        return CappedComparison(pure, nov, None, 0, result, _rank_effect(result))
    result = mann_whitney(kept, other)
    return CappedComparison(pure, nov, cap, n_pure - kept.size, result, _rank_effect(result))


def paper_capped(data: AnalysisData) -> tuple[CappedComparison, ...]:
    """The capped comparison for Darwinian and Lamarckian inheritance."""
    return tuple(capped_test(data, inh) for inh in PAPER_INHERITANCES)


# -- paired over seeds ----------------------------------------------------------------------------
@dataclass(frozen=True)
class PairedComparison:
    """The paired tests of a per-run metric between two conditions, pairing runs by seed.

    Attributes:
        a: the first condition.
        b: the second condition.
        metric: the per-run value compared (a key of :data:`METRICS`).
        seeds: the seeds with an analysed run in both conditions, ascending: pair i is the run
            of ``a`` and the run of ``b`` with seed ``seeds[i]``.
        only_a: seeds with an analysed run of ``a`` but none of ``b`` (left out).
        only_b: seeds with an analysed run of ``b`` but none of ``a`` (left out).
        t: the paired t-test.
        wilcoxon: the Wilcoxon signed-rank test.
        difference: mean of the per-seed differences a − b with its t 95 % interval.
        effect: Cohen's d_z with its noncentral-t 95 % interval.
        rank_effect: the matched-pairs rank-biserial correlation with its Fisher-z 95 % interval.
    """

    a: Condition
    b: Condition
    metric: str
    seeds: tuple[int, ...]
    only_a: tuple[int, ...]
    only_b: tuple[int, ...]
    t: PairedTResult
    wilcoxon: WilcoxonResult
    difference: Effect
    effect: Effect
    rank_effect: Effect

    @property
    def pairing_note(self) -> str:
        """What the pairing left out, e.g. ``1 seed only in a dropped``; empty if nothing."""
        parts = [
            f"{count(len(seeds), 'seed')} only in {side} dropped"
            for side, seeds in (("a", self.only_a), ("b", self.only_b))
            if seeds
        ]
        return ", ".join(parts)


def seed_values(data: AnalysisData, condition: Condition, metric: str) -> dict[int, float]:
    """Seed → ``metric`` of the condition's analysed run with that seed (finite values only).

    Raises:
        ValueError: two analysed runs of the condition share a seed (the store forbids this; only
            hand-made data can have it).
    """
    if metric not in METRICS:
        raise ConfigError(f"metric {metric!r} is unknown; use one of {', '.join(METRICS)}")
    seed_of = {r.run_id: r.seed for r in data.runs}
    series = data.series[condition]
    out: dict[int, float] = {}
    for run_id, value in zip(series.run_ids, getattr(series, METRICS[metric]), strict=True):
        seed = seed_of[run_id]
        if seed in out:
            raise ValueError(f"{condition.label} has two analysed runs with seed {seed}")
        if np.isfinite(value):
            out[seed] = float(value)
    return out


def paired_test(
    data: AnalysisData,
    a: Condition,
    b: Condition,
    metric: str = "final-mean-fitness",
    other: AnalysisData | None = None,
) -> PairedComparison:
    """The paired t-test and Wilcoxon signed-rank test of ``metric`` between ``a`` and ``b``.

    Runs are paired by seed: only seeds with an analysed run (with a finite value) in both
    conditions enter; the others are counted in ``only_a`` / ``only_b``. ``b``'s runs come from
    ``other`` when it is given (another experiment; a seed there draws the same initial bodies
    only where the two experiments' body settings agree).
    """
    va, vb = seed_values(data, a, metric), seed_values(other or data, b, metric)
    seeds = tuple(sorted(va.keys() & vb.keys()))
    only_a = tuple(sorted(va.keys() - vb.keys()))
    only_b = tuple(sorted(vb.keys() - va.keys()))
    xa = np.array([va[s] for s in seeds], dtype=float)
    xb = np.array([vb[s] for s in seeds], dtype=float)
    w = wilcoxon(xa, xb)
    if w.w_plus is None:
        rank = Effect("rank-biserial", None, None, None, reason=w.reason)
    else:
        rank = rank_biserial_paired(w.w_plus, w.n_used)
    return PairedComparison(
        a, b, metric, seeds, only_a, only_b, paired_t(xa, xb), w,
        paired_mean_difference(xa, xb), cohens_dz(xa, xb), rank,
    )  # fmt: skip


def paper_paired(
    data: AnalysisData, metric: str = "final-mean-fitness"
) -> tuple[PairedComparison, ...]:
    """The paired tests of the four comparisons of :data:`PAPER_WELCH`."""
    return tuple(paired_test(data, a, b, metric) for a, b in PAPER_WELCH)


# -- the modes beyond the paper -------------------------------------------------------------------
def mode_pairs(data: AnalysisData) -> tuple[tuple[Condition, Condition], ...]:
    """The comparisons of the modes beyond the paper that ``data`` shows (docs/inheritance.md).

    First each shown mode condition against ``lamarck`` with the same objective (what the mode
    changes in SPEC §6's transfer), in ``data.conditions`` order; then, for each mode shown with
    both objectives, its pure condition against its novelty one (what novelty costs it). Empty
    when no mode is shown.
    """
    modes = [c for c in data.conditions if c.inheritance not in PAPER_INHERITANCES]
    pairs = [(c, Condition("lamarck", c.novelty)) for c in modes]
    pairs += [
        (Condition(inh, False), Condition(inh, True))
        for inh in data.paired_inheritances
        if inh not in PAPER_INHERITANCES
    ]
    return tuple(pairs)


def mode_welch(
    data: AnalysisData, metric: str = "final-mean-fitness"
) -> tuple[WelchComparison, ...]:
    """Welch's test of each of :func:`mode_pairs`."""
    return tuple(welch_test(data, a, b, metric) for a, b in mode_pairs(data))


def mode_paired(
    data: AnalysisData, metric: str = "final-mean-fitness"
) -> tuple[PairedComparison, ...]:
    """The paired tests of each of :func:`mode_pairs` (the runs of a seed share P_0)."""
    return tuple(paired_test(data, a, b, metric) for a, b in mode_pairs(data))


def mode_initial(data: AnalysisData) -> tuple[MannWhitneyComparison, ...]:
    """Mann–Whitney U on the initial fitness of all offspring, for each of :func:`mode_pairs`."""
    return tuple(mann_whitney_test(data, Group(a), Group(b)) for a, b in mode_pairs(data))
