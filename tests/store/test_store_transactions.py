"""Writes are all-or-nothing: a failure half-way through leaves nothing behind."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from store_family import N_PARAMS, state

from lamarckctl.errors import StoreError
from lamarckctl.store import (
    LearningCurve,
    NewIndividual,
    NewParentLink,
    PopulationEntry,
    Store,
)
from lamarckctl.store import individuals as individuals_module
from lamarckctl.store.models import BestParams


def _full(run_id: int, slot: int = 0, **kw: object) -> NewIndividual:
    base: dict[str, object] = dict(
        run_id=run_id,
        generation=0,
        slot=slot,
        origin="init",
        genotype="{}",
        genotype_hash="h",
        n_modules=5,
        n_hinges=4,
        n_params=N_PARAMS,
        descriptors=[0.5] * 8,
        viable=True,
        fitness=1.0,
        start_state=state(1, 0),
        final_state=state(2, 3),
        curve=LearningCurve([1.0, 2.0], [0.5, 1.0]),
        best_params=np.ones(N_PARAMS),
    )
    base.update(kw)
    return NewIndividual(**base)  # type: ignore[arg-type]


def _counts(store: Store) -> dict[str, int]:
    c = store.count_rows()
    return {k: v for k, v in c.items() if k not in ("experiment", "run")}


@pytest.fixture
def run_id(store: Store) -> int:
    return store.create_run(store.create_experiment("e", {}).id, "darwin", False, 0).id


def test_a_failure_after_the_first_rows_leaves_nothing(
    store: Store, run_id: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Make the very last row of the transaction (best_params) fail, after the individual, its
    # CMA states and its learning curve were written in the same transaction.
    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(individuals_module, "BestParams", broken)
    with pytest.raises(RuntimeError, match="disk on fire"):
        store.add_individual(_full(run_id))
    assert set(_counts(store).values()) == {0}
    monkeypatch.setattr(individuals_module, "BestParams", BestParams)
    iid = store.add_individual(_full(run_id))  # the slot is free: nothing was left behind
    assert _counts(store)["cma_state"] == 2 and store.best_params(iid) is not None


def test_a_database_error_after_the_individual_row_rolls_back(
    store: Store, run_id: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    a = store.add_individual(_full(run_id))
    before = _counts(store)
    # With the parent check skipped, the database itself refuses the link to a missing parent
    # (a foreign key) when it is flushed, after the individual row was inserted.
    monkeypatch.setattr(Store, "_check_parents", lambda self, s, ind: None)
    bad = _full(
        run_id,
        generation=1,
        origin="crossover",
        parents=[NewParentLink(a, "crossover_a", True), NewParentLink(999, "crossover_b", False)],
    )
    with pytest.raises(StoreError, match="FOREIGN KEY constraint failed"):
        store.add_individual(bad)
    assert _counts(store) == before
    assert store.individuals(run_id, generation=1) == []


def test_a_state_that_is_not_json_is_refused_before_writing(store: Store, run_id: int) -> None:
    bad_state = state(3, 3)
    object.__setattr__(bad_state, "rng_state", {"state": object()})
    with pytest.raises(StoreError, match="rng_state is not plain JSON"):
        store.add_individual(_full(run_id, final_state=bad_state))
    assert set(_counts(store).values()) == {0}


def test_a_failed_generation_commit_leaves_no_population_rows(store: Store, run_id: int) -> None:
    a = store.add_individual(_full(run_id))
    with pytest.raises(Exception):  # noqa: B017
        store.commit_generation(run_id, 0, [PopulationEntry(a, 0)], archive=[a, 12345])
    assert store.count_rows()["population"] == 0 and store.count_rows()["archive"] == 0
    assert store.last_complete_generation(run_id) is None


def test_a_second_reader_never_sees_half_an_individual(tmp_path: Path) -> None:
    path = tmp_path / "s.db"
    writer = Store.open(path, create=True)
    reader = Store.open(path, readonly=True)
    run = writer.create_run(writer.create_experiment("e", {}).id, "darwin", False, 0).id
    seen: list[dict[str, int]] = []
    real = individuals_module.LearningCurvePoint

    def spy(**kw: object) -> object:
        # Called inside the writer's transaction, after the individual row was added.
        seen.append(reader.count_rows())
        return real(**kw)

    individuals_module.LearningCurvePoint = spy  # type: ignore[misc,assignment]
    try:
        writer.add_individual(_full(run))
    finally:
        individuals_module.LearningCurvePoint = real  # type: ignore[misc]
    assert seen and all(c["individual"] == 0 and c["cma_state"] == 0 for c in seen)
    assert reader.count_rows()["individual"] == 1
    writer.close()
    reader.close()
