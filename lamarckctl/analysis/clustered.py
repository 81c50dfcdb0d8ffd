"""The similarity tests of Fig. 4 with the run as the unit.

The paper's Mann–Whitney tests (:func:`~lamarckctl.analysis.comparisons.paper_similarity`)
treat every offspring as independent, but the offspring of one run share lineages, donors and
a population, so pooled over a few runs their p-values overstate the evidence. Here each run
contributes one number per group — the mean initial fitness of its offspring in the group —
and the groups are compared over runs:

- the two halves of one condition (``more`` vs ``less`` similar): paired by run (each run has
  both halves), the paired t-test of the per-run differences, with Cohen's d_z;
- the same half of two conditions: Welch's t-test over the runs of each, with Hedges' g.

The halves are split at the same pooled median as the paper's tests; a run without offspring
in a group has no value there (and, for the paired test, no pair).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lamarckctl.analysis.comparisons import (
    PAPER_SIMILARITY,
    Group,
    group_mask,
    similarity_median,
)
from lamarckctl.analysis.effects import (
    Effect,
    cohens_dz,
    hedges_g,
    mean_difference,
    paired_mean_difference,
)
from lamarckctl.analysis.paired import PairedTResult, paired_t
from lamarckctl.analysis.stats import WelchResult, welch
from lamarckctl.analysis.tidy import AnalysisData

__all__ = ["RunMeansComparison", "run_means", "run_means_test", "paper_similarity_by_run"]


@dataclass(frozen=True)
class RunMeansComparison:
    """Two groups of offspring compared through their runs' mean initial fitness.

    Attributes:
        a: the first group.
        b: the second group.
        paired: whether runs are paired (the two halves of one condition).
        runs_a: the runs with offspring in ``a`` (ids, ascending); for a paired test, the runs
            with offspring in both.
        runs_b: the same for ``b``.
        welch: Welch's test over runs (unpaired), else None.
        t: the paired t-test over runs (paired), else None.
        difference: mean a − mean b (of the per-run means; the mean per-run difference when
            paired) with its t 95 % interval.
        effect: Hedges' g (unpaired) or Cohen's d_z (paired) with its 95 % interval.
    """

    a: Group
    b: Group
    paired: bool
    runs_a: tuple[int, ...]
    runs_b: tuple[int, ...]
    welch: WelchResult | None
    t: PairedTResult | None
    difference: Effect
    effect: Effect


def run_means(data: AnalysisData, group: Group, median: float | None) -> dict[int, float]:
    """Each run's mean initial fitness over its offspring in ``group``, by run id."""
    mask = group_mask(data, group, median)
    runs = data.offspring.run_id[mask]
    values = data.offspring.initial_fitness[mask]
    return {int(r): float(values[runs == r].mean()) for r in np.unique(runs)}


def run_means_test(data: AnalysisData, a: Group, b: Group) -> RunMeansComparison:
    """Compare ``a`` and ``b`` over runs: paired by run when they are one condition's halves."""
    median = similarity_median(data)
    ma, mb = run_means(data, a, median), run_means(data, b, median)
    if a.condition == b.condition:
        both = tuple(sorted(ma.keys() & mb.keys()))
        xa = np.array([ma[r] for r in both], dtype=float)
        xb = np.array([mb[r] for r in both], dtype=float)
        return RunMeansComparison(
            a, b, True, both, both, None, paired_t(xa, xb),
            paired_mean_difference(xa, xb), cohens_dz(xa, xb),
        )  # fmt: skip
    ra, rb = tuple(sorted(ma)), tuple(sorted(mb))
    xa = np.array([ma[r] for r in ra], dtype=float)
    xb = np.array([mb[r] for r in rb], dtype=float)
    return RunMeansComparison(
        a, b, False, ra, rb, welch(xa, xb), None, mean_difference(xa, xb), hedges_g(xa, xb)
    )


def paper_similarity_by_run(data: AnalysisData) -> tuple[RunMeansComparison, ...]:
    """The comparisons of :data:`~lamarckctl.analysis.comparisons.PAPER_SIMILARITY`, by run."""
    return tuple(run_means_test(data, a, b) for a, b in PAPER_SIMILARITY)
