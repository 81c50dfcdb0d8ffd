"""The paper's figures, each drawn on a matplotlib Axes it is given (the caller saves it).

- :func:`plot_fitness` — mean locomotion fitness per generation per condition, CI bands (Fig. 1).
- :func:`plot_difference` — pure − combined fitness per generation per inheritance (Fig. 2).
- :func:`plot_similarity` — mean donor–offspring descriptor distance per generation (Fig. 3).
- :func:`plot_initial` — initial fitness by similarity group, Mann–Whitney p annotated (Fig. 4).
- :func:`plot_capped` — initial fitness of the capped pure conditions vs novelty (Fig. 5).
- :func:`plot_experiments` — Fig. 1's curves of several experiments on one Axes (not in the
  paper): each condition in its colour, each experiment in its own line style.

Every figure shows the conditions of ``data.conditions`` (by default the paper's four, then every
other condition with analysed runs; ``AnalysisData.showing`` picks others), each in its own
colour with its title in the legend. Colours follow the paper's text: Lamarckian red (pure) and
orange (novelty), Darwinian dark blue (pure) and light blue (novelty); each mode beyond the paper
has a hue of its own, dark without novelty and light with it. Nothing here chooses a backend or
writes a file.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from typing import TYPE_CHECKING, TypeVar

import numpy as np
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from lamarckctl.analysis.comparisons import (
    Group,
    capped_test,
    capped_values,
    initial_fitness,
    mann_whitney_test,
)
from lamarckctl.analysis.curves import (
    FITNESS_STATS,
    difference_bands,
    distance_bands,
    fitness_bands,
)
from lamarckctl.analysis.stats import MeanBand
from lamarckctl.analysis.summary import p_label
from lamarckctl.analysis.tidy import AnalysisData
from lamarckctl.conditions import ALL_CONDITIONS, Condition

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "COLORS",
    "INHERITANCE_COLORS",
    "FIGURES",
    "plot_fitness",
    "plot_difference",
    "plot_similarity",
    "plot_initial",
    "plot_capped",
    "plot_experiments",
]

#: Inheritance → (colour without novelty, colour with novelty).
_PALETTE: dict[str, tuple[str, str]] = {
    "darwin": ("#1f3b8c", "#6baed6"),
    "lamarck": ("#c62828", "#f28e2b"),
    "lamarck-mean": ("#1b5e20", "#81c784"),
    "lamarck-best": ("#4a148c", "#ba68c8"),
    "lamarck-gated": ("#5d4037", "#bcaaa4"),
    "lamarck-scaled": ("#006064", "#4dd0e1"),
}
COLORS: dict[Condition, str] = {c: _PALETTE[c.inheritance][c.novelty] for c in ALL_CONDITIONS}
INHERITANCE_COLORS: dict[str, str] = {inh: pair[0] for inh, pair in _PALETTE.items()}
_BAND_ALPHA = 0.2


K = TypeVar("K", bound=Hashable)


def _bands(
    ax: Axes,
    x: np.ndarray,
    bands: Mapping[K, MeanBand],
    labels: Mapping[K, str],
    colors: Mapping[K, str],
) -> None:
    """One mean line and one confidence band per key, in the mapping's order."""
    for key, band in bands.items():
        ax.plot(x, band.mean, color=colors[key], label=labels[key], linewidth=1.8)
        ax.fill_between(x, band.low, band.high, color=colors[key], alpha=_BAND_ALPHA, linewidth=0)


def _generation_axis(ax: Axes) -> None:
    ax.set_xlabel("generation")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def _level_text(bands: Mapping[K, MeanBand]) -> str:
    level = next(iter(bands.values())).level if bands else 0.95
    return f"bands: {level:.0%} CI over runs"


def plot_fitness(
    ax: Axes,
    data: AnalysisData,
    stat: str = "mean",
    level: float = 0.95,
    per_seed: bool = False,
) -> None:
    """Mean over runs of the population's mean (or max) locomotion fitness per generation.

    Draws one line and one band per condition of ``data.conditions``, in that order. With
    ``per_seed``, one thin line per run instead of the band (labelled with its seed at its
    last generation), so that a few seeds are seen as they are rather than through a band
    that two runs make very wide.
    """
    bands = fitness_bands(data, stat, level)
    if not per_seed:
        _bands(ax, data.generations, bands, {c: c.title for c in bands}, COLORS)
        title = _level_text(bands)
    else:
        seeds = {r.run_id: r.seed for r in data.runs}
        attr = FITNESS_STATS[stat]
        for cond, band in bands.items():
            series = data.series[cond]
            values = getattr(series, attr)
            for run_id, row in zip(series.run_ids, values, strict=True):
                ax.plot(data.generations, row, color=COLORS[cond], linewidth=0.9, alpha=0.55)
                done = np.flatnonzero(np.isfinite(row))
                if done.size:
                    g = done[-1]
                    ax.annotate(
                        f"s{seeds.get(run_id, '?')}",
                        (data.generations[g], row[g]),
                        fontsize="x-small",
                        color=COLORS[cond],
                        xytext=(2, 0),
                        textcoords="offset points",
                    )
            ax.plot(data.generations, band.mean, color=COLORS[cond], label=cond.title, lw=1.8)
        title = "thin: one run, sN = seed N; thick: mean"
    _generation_axis(ax)
    ax.set_ylabel(f"{stat} locomotion fitness of the population")
    ax.set_title(f"Locomotion fitness per generation ({title})")
    ax.legend(loc="best", fontsize="small")


def plot_difference(ax: Axes, data: AnalysisData, level: float = 0.95) -> None:
    """Pure − combined mean locomotion fitness per generation, per inheritance.

    Draws one line and one band per inheritance shown with both objectives (darwin and lamarck
    by default) and a dotted zero line.
    """
    bands = difference_bands(data, level)
    labels = {inh: _inheritance_title(inh) for inh in bands}
    _bands(ax, data.generations, bands, labels, INHERITANCE_COLORS)
    ax.axhline(0.0, color="0.4", linewidth=0.8, linestyle=":")
    _generation_axis(ax)
    ax.set_ylabel("pure − combined mean locomotion fitness")
    ax.set_title(f"Cost of novelty per generation ({_level_text(bands)})")
    if bands:
        ax.legend(loc="best", fontsize="small")
    else:
        _nothing(ax, "no inheritance shown both with and without novelty")


def plot_similarity(ax: Axes, data: AnalysisData, level: float = 0.95) -> None:
    """Mean donor–offspring descriptor distance per generation (lower: more similar).

    Draws one line and one band per condition shown; generation 0, which has no parents, is
    left out.
    """
    bands = distance_bands(data, level)
    x = data.generations[1:]
    sliced = {
        c: MeanBand(b.mean[1:], b.low[1:], b.high[1:], b.n[1:], b.level) for c, b in bands.items()
    }
    _bands(ax, x, sliced, {c: c.title for c in sliced}, COLORS)
    _generation_axis(ax)
    ax.set_ylabel("parent–offspring descriptor distance")
    ax.set_title(f"Parent–offspring dissimilarity ({_level_text(bands)})")
    ax.legend(loc="best", fontsize="small")


def _nothing(ax: Axes, what: str) -> None:
    """Say on the axes that the conditions shown leave nothing to draw."""
    ax.text(0.5, 0.5, what, ha="center", va="center", transform=ax.transAxes, color="0.4")


def _boxes(
    ax: Axes, values: Sequence[np.ndarray], positions: Sequence[float], colors: Sequence[str]
) -> None:
    if not values:
        return
    parts = ax.boxplot(
        [np.asarray(v, dtype=float) for v in values],
        positions=list(positions),
        widths=0.7,
        patch_artist=True,
        showfliers=True,
        medianprops={"color": "black"},
        flierprops={"markersize": 2, "alpha": 0.5},
    )
    for patch, color in zip(parts["boxes"], colors, strict=True):
        patch.set_facecolor(color)
        patch.set_alpha(0.8)
    for line in parts["medians"]:
        line.set_gid("median")  # lets callers (and tests) find the medians among the lines


def _bracket(ax: Axes, x0: float, x1: float, y: float, height: float, p: float | None) -> None:
    """A bracket from x0 to x1 at height y with the p-value above it."""
    ax.plot([x0, x0, x1, x1], [y, y + height, y + height, y], color="0.2", linewidth=0.8)
    ax.text((x0 + x1) / 2, y + height, p_label(p), ha="center", va="bottom", fontsize=7)


def _top(values: Sequence[np.ndarray]) -> float:
    finite = [np.max(v) for v in values if np.size(v)]
    return float(max(finite)) if finite else 1.0


def _span(values: Sequence[np.ndarray]) -> float:
    allv = [v for v in values if np.size(v)]
    if not allv:
        return 1.0
    joined = np.concatenate(allv)
    return float(np.ptp(joined)) or 1.0


def _inheritance_title(inheritance: str) -> str:
    """``Darwinian``, ``Lamarckian``, ``Lamarckian gated``, ...: the condition title's stem."""
    return Condition(inheritance, False).title.removesuffix(", locomotion only")


def plot_initial(ax: Axes, data: AnalysisData) -> None:
    """Initial fitness of the offspring by similarity group and condition (Fig. 4).

    Two clusters on x, "more similar" and "less similar" (split at the pooled median distance,
    see :func:`~lamarckctl.analysis.comparisons.similarity_median`), each with one box per
    condition shown. Brackets give the Mann–Whitney p of pure vs novelty within each inheritance
    shown with both, and cluster; the legend gives each condition's more-vs-less p.
    """
    shown = data.conditions
    width = len(shown) + 1  # one empty slot between the clusters
    values, positions, colors = [], [], []
    for k, sim in enumerate(("more", "less")):
        for j, cond in enumerate(shown):
            values.append(initial_fitness(data, Group(cond, sim)))
            positions.append(k * float(width) + j)
            colors.append(COLORS[cond])
    _boxes(ax, values, positions, colors)
    top, step = _top(values), 0.08 * _span(values)
    for k, sim in enumerate(("more", "less")):
        for i, inh in enumerate(data.paired_inheritances):
            pure, nov = Condition(inh, False), Condition(inh, True)
            p = mann_whitney_test(data, Group(pure, sim), Group(nov, sim)).result.p
            x0, x1 = k * width + shown.index(pure), k * width + shown.index(nov)
            _bracket(ax, x0, x1, top + step * (0.5 + 1.5 * i), step * 0.4, p)
    handles = []
    for cond in shown:  # legend entries carry the within-condition test
        p = mann_whitney_test(data, Group(cond, "more"), Group(cond, "less")).result.p
        label = f"{cond.title} (more vs less: {p_label(p)})"
        handles.append(Patch(facecolor=COLORS[cond], alpha=0.8, label=label))
    centre = (len(shown) - 1) / 2
    ax.set_xticks([centre, width + centre], ["more similar", "less similar"])
    ax.set_ylabel("initial fitness of the offspring")
    ax.set_title("Initial fitness by parent–offspring similarity (Mann–Whitney U, two-sided)")
    # Below the axes, so that it never hides a box.
    ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2, fontsize="x-small"
    )


def plot_capped(ax: Axes, data: AnalysisData) -> None:
    """Initial fitness of each pure condition, capped at its novelty condition's maximum (Fig. 5).

    Per inheritance shown with both objectives, two boxes: the pure condition's offspring whose
    fitness does not exceed the novelty condition's maximum, and the novelty condition's
    offspring; a bracket gives the Mann–Whitney p.
    """
    values, positions, colors, ticks, comps = [], [], [], [], []
    for i, inh in enumerate(data.paired_inheritances):
        kept, other, _ = capped_values(data, inh)
        comps.append(capped_test(data, inh))
        values += [kept, other]
        positions += [i * 3.0, i * 3.0 + 1]
        colors += [COLORS[Condition(inh, False)], COLORS[Condition(inh, True)]]
        name = _inheritance_title(inh)
        ticks += [
            (i * 3.0, f"{name}, locomotion only\ncapped ({comps[-1].n_dropped} dropped)\n"
                      f"n = {kept.size}"),
            (i * 3.0 + 1, f"{name}\n+ novelty\nn = {other.size}"),
        ]  # fmt: skip
    _boxes(ax, values, positions, colors)
    top, step = _top(values), 0.08 * _span(values)
    for i, comp in enumerate(comps):
        _bracket(ax, i * 3.0, i * 3.0 + 1, top + 0.5 * step, 0.4 * step, comp.result.p)
    ax.set_xticks([t for t, _ in ticks], [s for _, s in ticks], fontsize="small")
    ax.set_ylabel("initial fitness of the offspring")
    ax.set_title("Initial fitness, pure conditions capped at the novelty maximum")
    if not comps:
        _nothing(ax, "no inheritance shown both with and without novelty")


#: Figure name (as in ``lamarckctl plot NAME``) → drawing function.
FIGURES: dict[str, Callable[[Axes, AnalysisData], None]] = {
    "fitness": plot_fitness,
    "difference": plot_difference,
    "similarity": plot_similarity,
    "initial": plot_initial,
    "capped": plot_capped,
}


_LINE_STYLES = ("-", "--", ":", "-.")


def plot_experiments(
    ax: Axes, experiments: Sequence[AnalysisData], stat: str = "mean", level: float = 0.95
) -> None:
    """Mean locomotion fitness per generation of every condition with analysed runs in more
    than one of ``experiments``: the condition's colour, the experiment's line style (the
    first solid), with confidence bands over runs."""
    shared = [c for c in ALL_CONDITIONS if sum(d.series[c].n_runs > 0 for d in experiments) > 1]
    if not shared:
        _nothing(ax, "no condition has analysed runs in two of the experiments")
        return
    bands: dict[tuple[str, Condition], MeanBand] = {}
    for i, data in enumerate(experiments):
        style = _LINE_STYLES[i % len(_LINE_STYLES)]
        mine = fitness_bands(data.showing(shared), stat, level)
        for cond, band in mine.items():
            if data.series[cond].n_runs == 0:
                continue
            bands[(data.experiment, cond)] = band
            ax.plot(data.generations, band.mean, color=COLORS[cond], linestyle=style,
                    label=f"{data.experiment}: {cond.title}", linewidth=1.8)  # fmt: skip
            ax.fill_between(data.generations, band.low, band.high, color=COLORS[cond],
                            alpha=_BAND_ALPHA / 2, linewidth=0)  # fmt: skip
    _generation_axis(ax)
    ax.set_ylabel(f"{stat} locomotion fitness of the population")
    ax.set_title(f"Locomotion fitness per generation, by experiment ({_level_text(bands)})")
    ax.legend(loc="best", fontsize="small")
