"""Shared fixtures of the analysis tests: synthetic tidy data (and, in data tests, a store)."""

from __future__ import annotations

import numpy as np
import pytest

from lamarckctl.analysis.tidy import AnalysisData, Offspring, RunSeries, RunSummary
from lamarckctl.conditions import ALL_CONDITIONS, CONDITIONS, Condition

# Lamarckian pure runs are fitter and their offspring closer to their donors, as in the paper.
_FITNESS_BOOST = {"darwin,no-novelty": 0.2, "darwin,novelty": 0.1, "lamarck,no-novelty": 0.5,
                  "lamarck,novelty": 0.15}  # fmt: skip


def synthetic_data(
    runs: int = 3,
    generations: int = 5,
    per_generation: int = 6,
    seed: int = 0,
    extra: tuple[Condition, ...] = (),
) -> AnalysisData:
    """Made-up but plausible tidy data: the paper's four conditions and ``extra`` ones (modes
    beyond the paper), ``runs`` runs each, generations 0..G."""
    rng = np.random.default_rng(seed)
    g = np.arange(generations + 1)
    series = {}
    summaries = []
    rows = []
    run_id = 0
    ind_id = 0
    for cond in CONDITIONS + extra:
        ci = ALL_CONDITIONS.index(cond)
        boost = _FITNESS_BOOST.get(cond.label, 0.3)
        ids = []
        mean_f, max_f, dist = [], [], []
        for r in range(runs):
            run_id += 1
            ids.append(run_id)
            m = 0.1 + boost * np.log1p(g) + rng.normal(0, 0.05, g.size)
            mean_f.append(m)
            max_f.append(m + 0.3 + rng.uniform(0, 0.1, g.size))
            d_run = np.full(g.size, np.nan)
            for gen in range(1, generations + 1):
                d = rng.uniform(0.0, 0.6 if cond.novelty else 0.3, per_generation)
                d[0] = 0.0  # a clone of its donor
                init = rng.normal(boost * (1.0 - d), 0.05)
                fit = init + rng.uniform(0.2, 1.0, per_generation)
                for k in range(per_generation):
                    ind_id += 1
                    rows.append((ind_id, run_id, ci, gen, init[k], fit[k], d[k]))
                d_run[gen] = d.mean()
            dist.append(d_run)
            summaries.append(RunSummary(run_id, cond, 100 + r, "done", generations, generations))
        final_mean = np.array([row[-1] for row in mean_f])
        final_max = np.array([row[-1] for row in max_f])
        series[cond] = RunSeries(
            tuple(ids), np.array(mean_f), np.array(max_f), np.array(dist),
            final_mean, final_max,
        )  # fmt: skip
    return AnalysisData(
        experiment="synthetic",
        runs=tuple(summaries),
        series=series,
        offspring=Offspring.from_rows(rows),
        config={"evolution": {"generations": generations}},
        versions={"lamarckctl": "0.1.0"},
    )


@pytest.fixture
def synthetic():
    """:func:`synthetic_data` itself, for tests that need other sizes or conditions."""
    return synthetic_data


@pytest.fixture
def data() -> AnalysisData:
    """Synthetic tidy data: 4 conditions × 3 runs × generations 0..5, 6 offspring a generation."""
    return synthetic_data()


# -- a synthetic store, written through the Store API ---------------------------------------------
