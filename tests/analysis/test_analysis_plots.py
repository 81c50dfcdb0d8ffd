"""The figures' structure: lines, bands, boxes, labels, and the data they show."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import PolyCollection

from lamarckctl.analysis.comparisons import Group, capped_values, initial_fitness
from lamarckctl.analysis.plots import (
    COLORS,
    FIGURES,
    plot_capped,
    plot_difference,
    plot_fitness,
    plot_initial,
    plot_similarity,
)
from lamarckctl.analysis.tidy import AnalysisData, Offspring, RunSeries
from lamarckctl.conditions import CONDITIONS, Condition


@pytest.fixture
def ax():
    fig, axes = plt.subplots()
    yield axes
    plt.close(fig)


def _bands(ax):
    return [c for c in ax.collections if isinstance(c, PolyCollection)]


def test_fitness_per_seed_draws_every_run_and_the_mean_without_bands(ax, data):
    plot_fitness(ax, data, per_seed=True)
    assert _bands(ax) == []
    lines = ax.get_lines()
    runs = sum(len(data.series[c].run_ids) for c in CONDITIONS)
    assert len(lines) == runs + 4
    drawn = [np.asarray(line.get_ydata()) for line in lines]
    for cond in CONDITIONS:
        for row in data.series[cond].mean_fitness:
            assert any(np.allclose(row, y, equal_nan=True) for y in drawn)
    means = [line for line in lines if line.get_label() in {c.title for c in CONDITIONS}]
    assert len(means) == 4
    for line, cond in zip(means, CONDITIONS, strict=True):
        np.testing.assert_allclose(line.get_ydata(), data.series[cond].mean_fitness.mean(axis=0))
    seeds = {r.run_id: r.seed for r in data.runs}
    labels = {t.get_text() for t in ax.texts}
    assert labels == {f"s{seeds.get(r, '?')}" for c in CONDITIONS for r in data.series[c].run_ids}
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [c.title for c in CONDITIONS]


def test_fitness_figure_has_one_line_and_band_per_condition(ax, data):
    plot_fitness(ax, data)
    lines = ax.get_lines()
    assert len(lines) == 4 and len(_bands(ax)) == 4
    for line, cond in zip(lines, CONDITIONS, strict=True):
        np.testing.assert_allclose(line.get_xdata(), np.arange(6))
        np.testing.assert_allclose(line.get_ydata(), data.series[cond].mean_fitness.mean(axis=0))
        assert line.get_label() == cond.title
        assert matplotlib.colors.same_color(line.get_color(), COLORS[cond])
    assert ax.get_xlabel() == "generation"
    assert "mean locomotion fitness" in ax.get_ylabel()
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [c.title for c in CONDITIONS]


def test_fitness_figure_can_follow_the_max(ax, data):
    plot_fitness(ax, data, stat="max")
    np.testing.assert_allclose(
        ax.get_lines()[2].get_ydata(), data.series[CONDITIONS[2]].max_fitness.mean(axis=0)
    )


def test_band_encloses_the_mean(ax, data):
    plot_fitness(ax, data)
    band = _bands(ax)[0]
    ys = band.get_paths()[0].vertices[:, 1]
    mean = ax.get_lines()[0].get_ydata()
    assert ys.min() <= mean.min() and ys.max() >= mean.max()


def test_difference_figure_shows_pure_minus_novelty(ax, data):
    plot_difference(ax, data)
    lines = ax.get_lines()
    assert len(lines) == 3 and len(_bands(ax)) == 2  # darwin, lamarck, the zero line
    for line, inh in zip(lines[:2], ("darwin", "lamarck"), strict=True):
        pure = data.series[Condition(inh, False)].mean_fitness.mean(axis=0)
        nov = data.series[Condition(inh, True)].mean_fitness.mean(axis=0)
        np.testing.assert_allclose(line.get_ydata(), pure - nov)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["Darwinian", "Lamarckian"]
    assert "pure − combined" in ax.get_ylabel()


def test_similarity_figure_starts_at_generation_one(ax, data):
    plot_similarity(ax, data)
    lines = ax.get_lines()
    assert len(lines) == 4 and len(_bands(ax)) == 4
    np.testing.assert_allclose(lines[0].get_xdata(), np.arange(1, 6))
    cond = CONDITIONS[0]
    np.testing.assert_allclose(
        lines[0].get_ydata(), data.series[cond].mean_distance[:, 1:].mean(axis=0)
    )
    assert "descriptor distance" in ax.get_ylabel()


def _box_medians(ax, n):
    meds = [ln for ln in ax.get_lines() if ln.get_gid() == "median"]
    assert len(meds) == n
    return [float(np.mean(m.get_ydata())) for m in meds]


def test_initial_figure_has_eight_boxes_and_annotated_p_values(ax, data):
    plot_initial(ax, data)
    assert len(ax.patches) == 8  # box patches (patch_artist)
    medians = _box_medians(ax, 8)
    expected = [
        np.median(initial_fitness(data, Group(c, sim)))
        for sim in ("more", "less")
        for c in CONDITIONS
    ]
    np.testing.assert_allclose(medians, expected)
    p_texts = [t.get_text() for t in ax.texts if t.get_text().startswith("p ")]
    assert len(p_texts) == 4  # pure vs novelty, per inheritance and similarity group
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(legend) == 4 and all("more vs less: p " in s for s in legend)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["more similar", "less similar"]


def test_capped_figure_shows_the_capped_values(ax, data):
    plot_capped(ax, data)
    assert len(ax.patches) == 4
    medians = _box_medians(ax, 4)
    expected = []
    for inh in ("darwin", "lamarck"):
        kept, other, _ = capped_values(data, inh)
        expected += [np.median(kept), np.median(other)]
    np.testing.assert_allclose(medians, expected)
    assert sum(t.get_text().startswith("p ") for t in ax.texts) == 2
    assert "capped" in ax.get_xticklabels()[0].get_text()


def _empty_data(generations: int = 3) -> AnalysisData:
    series = {c: RunSeries.empty(generations + 1) for c in CONDITIONS}
    return AnalysisData("empty", (), series, Offspring.from_rows([]))


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_every_figure_draws_without_data(ax, name):
    FIGURES[name](ax, _empty_data())
    ax.figure.canvas.draw()  # renders without raising
    p_texts = [t.get_text() for t in ax.texts if t.get_text().startswith("p ")]
    assert all(t == "p = n/a" for t in p_texts)
