"""What a run stores of its covariances: rebuilt starts, factored finals, pruning of chains."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from drivertools import drive, make_store

from lamarckctl.store.api import Store
from lamarckctl.store.codecs import update_tolerance
from lamarckctl.workers import InlineWorkers
from lamarckctl.workers.lifetime import run_lifetime
from lamarckctl.workers.tasks import LifetimeResult


class _Recording(InlineWorkers):
    """Inline workers that keep, for every result, the states each lifetime really had.

    The driver gets the encoded result; the lifetime is run once more without an encoding to
    see its dense states (results depend on the task alone, so it is the same lifetime).
    """

    def __init__(self) -> None:
        super().__init__()
        self.results: dict[tuple[int, int, int], LifetimeResult] = {}

    def _run(self, future, task):  # type: ignore[no-untyped-def]
        super()._run(future, task)
        if future.done() and future.exception() is None and future.result().ok:
            res = run_lifetime(dataclasses.replace(task, encoding=None))
            assert res.fitness == future.result().fitness
            self.results[(res.run_id, res.key.generation, res.key.slot)] = res


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    path = tmp_path_factory.mktemp("recorded") / "rec.db"
    make_store(path)
    pool = _Recording()
    outcomes = drive(path, workers=pool)
    assert [o.status for o in outcomes] == ["done", "done"]
    return path, pool.results


def test_a_rebuilt_start_is_the_start_the_lifetime_used_bit_for_bit(recorded):
    path, results = recorded
    codecs = set()
    with Store.open(path, readonly=True) as st:
        for run in st.list_runs():
            for ind in st.individuals(run.id):
                res = results.get((run.id, ind.generation, ind.slot))
                if res is None or not res.ok:
                    continue
                used, back = res.start_state, st.get_cma_state(ind.id, "start")
                assert back is not None
                assert back.cov.tobytes() == used.cov.tobytes()
                assert back.mean.tobytes() == used.mean.tobytes() and back.sigma == used.sigma
                assert back.rng_state == used.rng_state
                (codec, size, err) = st.query(
                    "SELECT cov_codec, cov_bytes, cov_error FROM cma_state "
                    "WHERE individual_id = :i AND phase = 'start'",
                    {"i": ind.id},
                ).rows[0]
                assert (size, err) == (0, 0.0)  # nothing stored, nothing lost
                codecs.add(codec)
    # Both kinds occur: default starts, and inherited ones that are not the identity.
    assert codecs == {"identity", "inherited"}


def test_a_factored_final_decodes_within_its_recorded_error(recorded):
    path, results = recorded
    depths = []
    with Store.open(path, readonly=True) as st:
        rows = st.query(
            "SELECT c.individual_id, i.run_id, i.birth_generation, i.slot, c.cov_codec, "
            "c.cov_bytes, c.cov_error, c.dim FROM cma_state AS c "
            "JOIN individual AS i ON i.id = c.individual_id WHERE c.phase = 'final'"
        ).rows
        for iid, run_id, gen, slot, codec, size, err, dim in rows:
            lived = results[(run_id, gen, slot)].final_state
            back = st.get_cma_state(iid, "final")
            got = float(np.abs(back.cov - lived.cov).max())
            assert codec == "lowrank-f32"  # one CMA generation: 5 vectors, far below n / 5
            assert got == err  # the recorded error is the real one ...
            assert 0 < err <= update_tolerance(lived.cov_update, lived.cov)  # ... and bounded
            assert size < 4 * dim * (lived.cov_update.rank + 1) + 100  # about the vectors alone
            assert np.array_equal(back.cov, back.cov.T)
            depths.append(_chain_depth(st, iid))
    assert max(depths) >= 2  # some were rebuilt through a donor's factored final


def _chain_depth(st: Store, iid: int) -> int:
    """Factored finals summed to rebuild ``iid``'s final: 1 + its donor's, if it inherited."""
    (start,) = st.query(
        "SELECT cov_codec FROM cma_state WHERE individual_id = :i AND phase = 'start'", {"i": iid}
    ).rows[0]
    donor = st.donor(iid)
    return 1 + (_chain_depth(st, donor) if start == "inherited" and donor is not None else 0)


def test_pruning_to_none_keeps_what_a_kept_factored_final_is_rebuilt_from(tmp_path, reference):
    path = tmp_path / "none.db"
    make_store(path, overrides={"store": {"covariance": "none"}})
    drive(path)
    with Store.open(path, readonly=True) as st:
        for run in st.list_runs():
            members = {e.individual_id for e in st.population(run.id, run.current_generation)}
            kept = {
                r[0]
                for r in st.query(
                    "SELECT c.individual_id FROM cma_state AS c JOIN individual AS i "
                    "ON i.id = c.individual_id WHERE i.run_id = :r AND c.phase = 'final' "
                    "AND c.cov IS NOT NULL",
                    {"r": run.id},
                ).rows
            }
            ok = {i.id for i in st.individuals(run.id) if i.status.value == "ok"}
            assert ok & members <= kept  # every learned member keeps its final C ...
            assert kept < ok  # ... some others lost theirs ...
            for iid in kept:  # ... and what is kept still decodes (its chain is all there)
                assert st.get_cma_state(iid, "final") is not None
            extra = kept - members
            for iid in extra:  # kept beyond the members: only donors some kept final needs
                assert st.children(iid)
