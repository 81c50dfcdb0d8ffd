"""Loading tidy data from a store written through the Store API."""

from __future__ import annotations

import numpy as np
import pytest

from lamarckctl.analysis.data import load, load_path
from lamarckctl.conditions import CONDITIONS, Condition
from lamarckctl.errors import StoreError
from lamarckctl.store.api import Store


def test_runs_and_their_statuses(store_truth):
    data = load_path(store_truth.path)
    assert data.experiment == "synthetic"
    assert len(data.runs) == 9
    unfinished = [r for r in data.runs if not r.analysed]
    assert [r.run_id for r in unfinished] == [store_truth.unfinished_run]
    assert unfinished[0].status == "interrupted" and unfinished[0].generations_done == 1
    assert {r.status for r in data.runs if r.analysed} == {"done"}
    assert all(r.generations_planned == 2 for r in data.runs)


def test_series_hold_the_population_fitness_of_each_done_run(store_truth):
    data = load_path(store_truth.path)
    assert data.n_generations == 3
    for cond in CONDITIONS:
        s = data.series[cond]
        assert list(s.run_ids) == store_truth.run_ids[cond.label]
        for row, run_id in enumerate(s.run_ids):
            for g in range(3):
                assert s.mean_fitness[row, g] == pytest.approx(
                    store_truth.mean_fitness[(run_id, g)]
                )
            assert s.final_mean_fitness[row] == pytest.approx(store_truth.final_mean[run_id])
            assert s.final_max_fitness[row] == pytest.approx(store_truth.final_max[run_id])
        assert np.all(np.isnan(s.mean_distance[:, 0]))
        assert np.all(np.isfinite(s.mean_distance[:, 1:]))


def test_offspring_are_the_viable_learned_ones_with_their_donor_distance(store_truth):
    data = load_path(store_truth.path)
    done = {r for runs in store_truth.run_ids.values() for r in runs}
    expected = sorted(o for o in store_truth.offspring if o[1] in done)
    off = data.offspring
    got = sorted(
        zip(off.individual_id.tolist(), off.run_id.tolist(), off.generation.tolist(),
            off.initial_fitness.tolist(), off.fitness.tolist(), off.distance.tolist(), strict=True)
    )  # fmt: skip
    assert len(got) == len(expected) > 0
    for g, e in zip(got, expected, strict=True):
        assert g[:3] == e[:3]
        np.testing.assert_allclose(g[3:], e[3:])
    run_cond = {r.run_id: r.condition for r in data.runs}
    for rid, ci in zip(off.run_id, off.condition, strict=True):
        assert CONDITIONS[ci] == run_cond[int(rid)]


def test_include_unfinished_analyses_the_interrupted_run_at_its_last_generation(store_truth):
    data = load_path(store_truth.path, include_unfinished=True)
    ln = data.series[Condition("lamarck", True)]
    assert store_truth.unfinished_run in ln.run_ids
    row = ln.run_ids.index(store_truth.unfinished_run)
    assert np.isnan(ln.mean_fitness[row, 2])
    assert ln.final_mean_fitness[row] == pytest.approx(
        store_truth.mean_fitness[(store_truth.unfinished_run, 1)]
    )
    # offspring of the uncommitted generation 2 are left out
    mine = data.offspring.generation[data.offspring.run_id == store_truth.unfinished_run]
    assert mine.size > 0 and mine.max() == 1


def test_choosing_an_experiment(store_truth):
    with Store.open(store_truth.path, readonly=True) as store:
        assert load(store, "synthetic").experiment == "synthetic"
        assert load(store, "1").experiment == "synthetic"
        with pytest.raises(StoreError, match="no experiment 'nope'"):
            load(store, "nope")


def test_a_store_without_experiments_says_so(tmp_path):
    Store.open(tmp_path / "empty.db", create=True).close()
    with pytest.raises(StoreError, match="lamarckctl init"):
        load_path(tmp_path / "empty.db")


def test_a_missing_store_is_a_store_error(tmp_path):
    with pytest.raises(StoreError, match="no store"):
        load_path(tmp_path / "missing.db")
