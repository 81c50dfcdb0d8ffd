"""The analyses with the inheritance modes beyond the paper: any conditions, any pairs."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import PolyCollection
from scipy import stats as sps

from lamarckctl.analysis.comparisons import (
    Group,
    capped_values,
    initial_fitness,
    mode_pairs,
    paired_test,
    similarity_median,
    welch_test,
)
from lamarckctl.analysis.plots import (
    COLORS,
    FIGURES,
    plot_capped,
    plot_difference,
    plot_fitness,
    plot_initial,
)
from lamarckctl.analysis.report import report_html
from lamarckctl.analysis.summary import summarize
from lamarckctl.analysis.tidy import AnalysisData, Offspring, RunSeries
from lamarckctl.conditions import ALL_CONDITIONS, CONDITIONS, Condition

GN = Condition("lamarck-gated", True)
BP, BN = Condition("lamarck-best", False), Condition("lamarck-best", True)
LN = Condition("lamarck", True)
L = Condition("lamarck", False)
EXTRA = (GN, BP, BN)


@pytest.fixture
def ax():
    fig, axes = plt.subplots()
    yield axes
    plt.close(fig)


@pytest.fixture
def modes(synthetic) -> AnalysisData:
    """The paper's four conditions and three of the modes (3 runs each)."""
    return synthetic(extra=EXTRA)


def test_every_condition_has_its_own_colour_and_title() -> None:
    assert set(COLORS) == set(ALL_CONDITIONS)
    assert len(set(COLORS.values())) == len(ALL_CONDITIONS)
    assert len({c.title for c in ALL_CONDITIONS}) == len(ALL_CONDITIONS)
    # The paper's colours are kept.
    assert COLORS[Condition("lamarck", False)] == "#c62828"
    assert COLORS[Condition("darwin", True)] == "#6baed6"


def test_the_default_shows_the_papers_four_then_the_modes_with_runs(modes, data) -> None:
    assert data.conditions == CONDITIONS  # no mode runs: as before
    assert modes.conditions == CONDITIONS + (BP, BN, GN)  # ALL_CONDITIONS order
    assert modes.inheritances == ("darwin", "lamarck", "lamarck-best", "lamarck-gated")
    assert modes.paired_inheritances == ("darwin", "lamarck", "lamarck-best")
    # Every condition has a series, empty where it has no runs.
    assert set(modes.series) == set(ALL_CONDITIONS)
    assert modes.series[Condition("lamarck-scaled", True)].n_runs == 0
    picked = modes.showing([GN, LN, GN])
    assert picked.conditions == (GN, LN) and picked.paired_inheritances == ()


def test_fitness_figure_draws_any_conditions_in_their_colours(ax, modes) -> None:
    plot_fitness(ax, modes)
    lines = ax.get_lines()
    assert len(lines) == 7
    assert len([c for c in ax.collections if isinstance(c, PolyCollection)]) == 7
    for line, cond in zip(lines, modes.conditions, strict=True):
        np.testing.assert_allclose(line.get_ydata(), modes.series[cond].mean_fitness.mean(axis=0))
        assert line.get_label() == cond.title
        assert matplotlib.colors.same_color(line.get_color(), COLORS[cond])
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == [c.title for c in modes.conditions]


def test_fitness_figure_of_chosen_conditions(ax, modes) -> None:
    plot_fitness(ax, modes.showing([GN, LN]))
    assert [ln.get_label() for ln in ax.get_lines()] == [GN.title, LN.title]


def test_difference_figure_has_every_inheritance_with_both_objectives(ax, modes) -> None:
    plot_difference(ax, modes)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["Darwinian", "Lamarckian", "Lamarckian best parameters"]
    pure = modes.series[BP].mean_fitness.mean(axis=0)
    nov = modes.series[BN].mean_fitness.mean(axis=0)
    np.testing.assert_allclose(ax.get_lines()[2].get_ydata(), pure - nov)


def test_initial_figure_has_a_box_per_condition_and_group(ax, modes) -> None:
    plot_initial(ax, modes)
    n = len(modes.conditions)
    assert len(ax.patches) == 2 * n
    meds = [float(np.mean(m.get_ydata())) for m in ax.get_lines() if m.get_gid() == "median"]
    expected = [
        np.median(initial_fitness(modes, Group(c, sim)))
        for sim in ("more", "less")
        for c in modes.conditions
    ]
    np.testing.assert_allclose(meds, expected)
    colours = [p.get_facecolor() for p in ax.patches]
    want = [COLORS[c] for _ in range(2) for c in modes.conditions]
    assert all(matplotlib.colors.same_color(a[:3], b) for a, b in zip(colours, want, strict=True))
    # Brackets: pure vs novelty for the three inheritances with both, in both groups.
    assert sum(t.get_text().startswith("p ") for t in ax.texts) == 6
    assert len(ax.get_legend().get_texts()) == n


def test_capped_figure_has_every_inheritance_with_both_objectives(ax, modes) -> None:
    plot_capped(ax, modes)
    assert len(ax.patches) == 6
    kept, other, _ = capped_values(modes, "lamarck-best")
    meds = [float(np.mean(m.get_ydata())) for m in ax.get_lines() if m.get_gid() == "median"]
    np.testing.assert_allclose(meds[4:], [np.median(kept), np.median(other)])


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_every_figure_draws_modes_without_data(ax, name) -> None:
    series = {c: RunSeries.empty(4) for c in CONDITIONS}
    empty = AnalysisData("empty", (), series, Offspring.from_rows([]))
    FIGURES[name](ax, empty.showing([GN, Condition("lamarck-scaled", False)]))
    ax.figure.canvas.draw()


def test_any_two_conditions_can_be_tested(modes) -> None:
    w = welch_test(modes, GN, BN)
    ref = sps.ttest_ind(
        modes.series[GN].final_mean_fitness, modes.series[BN].final_mean_fitness, equal_var=False
    )
    assert w.result.p == pytest.approx(ref.pvalue, rel=1e-12)
    p = paired_test(modes, BN, LN)
    assert p.seeds == (100, 101, 102)
    ref = sps.ttest_rel(modes.series[BN].final_mean_fitness, modes.series[LN].final_mean_fitness)
    assert p.t.p == pytest.approx(ref.pvalue, rel=1e-12)


def test_the_similarity_split_is_that_of_the_papers_conditions(modes, synthetic) -> None:
    # Adding mode runs to an experiment leaves the paper's tests as they were.
    paper_only = synthetic()
    assert similarity_median(modes) == similarity_median(paper_only)
    off = modes.offspring
    paper = np.isin(off.condition, [ALL_CONDITIONS.index(c) for c in CONDITIONS])
    assert similarity_median(modes) == np.median(off.distance[paper])
    # Without the paper's conditions, the split is that of every offspring.
    only_modes = AnalysisData(
        "m", modes.runs, {**{c: modes.series[c] for c in CONDITIONS}}, off.where(~paper)
    )
    assert similarity_median(only_modes) == np.median(off.distance[~paper])


def test_mode_pairs_compare_each_mode_with_lamarck_then_its_objectives(modes, data) -> None:
    assert mode_pairs(data) == ()
    assert mode_pairs(modes) == ((BP, L), (BN, LN), (GN, LN), (BP, BN))


def test_the_summary_adds_the_modes_after_the_papers_rows(modes, data) -> None:
    paper = summarize(data)
    rows = summarize(modes)
    assert [r.section for r in rows[: len(paper)]] == [r.section for r in paper]
    extra = rows[len(paper) :]
    pairs = [(a.label, b.label) for a, b in mode_pairs(modes)]
    assert [(r.a, r.b) for r in extra if r.section == "modes-fitness"] == pairs
    assert [(r.a, r.b) for r in extra if r.section == "modes-initial"] == pairs
    paired = [(r.test, r.a, r.b) for r in extra if r.section == "modes-paired"]
    assert paired == [(t, a, b) for a, b in pairs for t in ("paired-t", "wilcoxon")]
    welch = next(r for r in extra if r.section == "modes-fitness" and r.a == GN.label)
    ref = sps.ttest_ind(
        modes.series[GN].final_mean_fitness, modes.series[LN].final_mean_fitness, equal_var=False
    )
    assert welch.p == pytest.approx(ref.pvalue, rel=1e-12)
    mw = next(r for r in extra if r.section == "modes-initial" and r.a == BN.label)
    xa, xb = modes.offspring.of(BN).initial_fitness, modes.offspring.of(LN).initial_fitness
    assert mw.p == pytest.approx(sps.mannwhitneyu(xa, xb).pvalue, rel=1e-12)


def test_the_report_lists_the_mode_runs_and_their_tests(modes) -> None:
    html = report_html(modes, summarize(modes), {}, similarity_median(modes))
    for cond in modes.conditions:
        assert f"<td>{cond.label}</td>" in html
    assert "Inheritance modes beyond the paper, final-generation fitness" in html
    assert "Inheritance modes beyond the paper, paired over seeds" in html
