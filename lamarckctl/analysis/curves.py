"""Per-generation curves behind the paper's line figures (Figs. 1–3), from tidy data.

Each curve is a :class:`~lamarckctl.analysis.stats.MeanBand` over generations 0..G: the mean
over runs of a per-run value with a t-based confidence band over runs.
"""

from __future__ import annotations

from lamarckctl.analysis.stats import MeanBand, difference_ci, mean_ci
from lamarckctl.analysis.tidy import AnalysisData
from lamarckctl.conditions import Condition

__all__ = ["FITNESS_STATS", "fitness_bands", "difference_bands", "distance_bands"]

#: Which population statistic a fitness curve follows.
FITNESS_STATS: dict[str, str] = {"mean": "mean_fitness", "max": "max_fitness"}


def fitness_bands(
    data: AnalysisData, stat: str = "mean", level: float = 0.95
) -> dict[Condition, MeanBand]:
    """Mean over runs of each run's population mean (or max) locomotion fitness (Fig. 1).

    One band per condition of ``data.conditions``, in that order.

    Args:
        data: the experiment's tidy data.
        stat: ``mean`` or ``max`` of the population P_g.
        level: confidence level of the bands.
    """
    if stat not in FITNESS_STATS:
        raise ValueError(f"stat must be one of {list(FITNESS_STATS)}, got {stat!r}")
    attr = FITNESS_STATS[stat]
    return {c: mean_ci(getattr(data.series[c], attr), level) for c in data.conditions}


def difference_bands(data: AnalysisData, level: float = 0.95) -> dict[str, MeanBand]:
    """Pure − combined mean locomotion fitness per generation, per inheritance (Fig. 2).

    The band is Welch's interval of the difference of the two conditions' means over runs; one
    per inheritance shown with both objectives (``data.paired_inheritances``).

    Returns:
        ``{"darwin": band, "lamarck": band, ...}``.
    """
    return {
        inh: difference_ci(
            data.series[Condition(inh, False)].mean_fitness,
            data.series[Condition(inh, True)].mean_fitness,
            level,
        )
        for inh in data.paired_inheritances
    }


def distance_bands(data: AnalysisData, level: float = 0.95) -> dict[Condition, MeanBand]:
    """Mean donor–offspring descriptor distance per generation, per condition shown (Fig. 3).

    Generation 0 has no parents, so its entries are NaN.
    """
    return {c: mean_ci(data.series[c].mean_distance, level) for c in data.conditions}
