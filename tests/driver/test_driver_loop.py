"""The driver: worker independence, failed individuals, claims, Ctrl-C, generation boundaries."""

from __future__ import annotations

import os
import signal
import socket

import numpy as np
import pytest
from drivertools import TINY, drive, make_store, snapshot
from faults import INJECTED, fail_lifetimes

from lamarckctl.body import Body
from lamarckctl.config import config_from_json, config_from_mapping
from lamarckctl.driver import Driver, NullProgress
from lamarckctl.errors import RunStateError
from lamarckctl.evolve import inherit
from lamarckctl.store.api import Store
from lamarckctl.workers import InlineWorkers, ProcessWorkers


def test_two_process_workers_give_the_store_of_one_inline_worker(tmp_path, reference):
    path = tmp_path / "pool.db"
    make_store(path)
    outcomes = drive(path, workers=ProcessWorkers(2))
    assert {o.status for o in outcomes} == {"done"}
    assert snapshot(path) == reference


@pytest.mark.slow
def test_one_and_two_process_workers_give_identical_stores(tmp_path):
    one, two = tmp_path / "one.db", tmp_path / "two.db"
    make_store(one)
    make_store(two)
    drive(one, workers=ProcessWorkers(1))
    drive(two, workers=ProcessWorkers(2))
    assert snapshot(one) == snapshot(two)


def test_a_failed_lifetime_is_recorded_and_the_run_goes_on(tmp_path, monkeypatch):
    path = tmp_path / "fail.db"
    (run_id,) = make_store(path, conditions=(("darwin", False, 3),))
    fail_lifetimes(monkeypatch, (0, 2), (1, 1))
    (outcome,) = drive(path)
    assert outcome.status == "done"
    with Store.open(path, readonly=True) as st:
        by_key = {(i.generation, i.slot): i for i in st.individuals(run_id)}
        for key in ((0, 2), (1, 1)):
            bad = by_key[key]
            if not bad.viable:
                continue  # a non-viable body is never simulated, so it cannot fail
            assert bad.status.value == "failed"
            assert bad.reason == INJECTED
            assert bad.fitness is None and st.get_cma_state(bad.id, "final") is None
        # Darwinian: every lifetime, offspring included, starts from mean 0, sigma0, C = I.
        sigma0 = config_from_json(st.get_experiment("tiny").config).learning.sigma0
        for ind in by_key.values():
            start = st.get_cma_state(ind.id, "start")
            if ind.status.value != "ok":
                continue
            assert not start.mean.any() and start.sigma == sigma0
            np.testing.assert_array_equal(start.cov, np.eye(ind.n_params))
        failed = {i.id for i in by_key.values() if i.status.value == "failed"}
        assert failed, "the fault hook should have failed at least one viable lifetime"
        # A failure ranks below everything else: it survives only if P_0 has nobody better.
        for g in (1, 2):
            assert failed.isdisjoint(e.individual_id for e in st.population(run_id, g))
        assert st.get_run(run_id).current_generation == TINY["evolution"]["generations"]


def test_a_run_held_by_another_live_driver_is_refused(tmp_path):
    path = tmp_path / "held.db"
    (run_id,) = make_store(path, conditions=(("lamarck", True, 1),))
    with Store.open(path) as other:
        other.claim_run(run_id, "elsewhere", 4242)  # fresh heartbeat, another host
    with Store.open(path) as st, InlineWorkers() as pool:
        with pytest.raises(RunStateError, match="being driven by elsewhere"):
            Driver(st, pool).run([run_id])
        assert st.get_run(run_id).driver_host == "elsewhere"
        assert st.count_rows()["individual"] == 0


def test_several_runs_skip_the_held_one_and_run_the_rest(tmp_path):
    path = tmp_path / "some.db"
    held, free = make_store(path, conditions=(("lamarck", True, 1), ("darwin", True, 1)))
    with Store.open(path) as other:
        other.claim_run(held, "elsewhere", 4242)
    outcomes = drive(path, run_ids=[held, free])
    assert [(o.run_id, o.status) for o in outcomes] == [(held, "skipped"), (free, "done")]


def test_a_run_left_by_a_dead_driver_on_this_host_is_taken_over(tmp_path):
    path = tmp_path / "dead.db"
    (run_id,) = make_store(path, conditions=(("darwin", False, 2),))
    dead_pid = 2**22 - 7  # above the default pid_max: no such process
    with Store.open(path) as other:
        other.claim_run(run_id, socket.gethostname(), dead_pid)
    (outcome,) = drive(path, run_ids=[run_id])
    assert outcome.status == "done"


class _CtrlCAfter(NullProgress):
    """Sends SIGINT to this process after the n-th committed individual."""

    def __init__(self, n: int) -> None:
        self.n = n

    def individual_done(self, run_id, generation, slot, status, fitness) -> None:
        self.n -= 1
        if self.n == 0:
            os.kill(os.getpid(), signal.SIGINT)  # arrives inside the commit's critical section


def test_ctrl_c_leaves_runs_interrupted_and_resume_finishes_them_identically(tmp_path, reference):
    path = tmp_path / "ctrlc.db"
    make_store(path)
    with pytest.raises(KeyboardInterrupt):
        drive(path, progress=_CtrlCAfter(5))
    with Store.open(path, readonly=True) as st:
        runs = st.list_runs()
        assert {r.status.value for r in runs} == {"interrupted"}
        # Deferred to the end of the commit: the fifth individual is stored.
        assert st.count_rows()["individual"] >= 5
    drive(path)
    assert snapshot(path) == reference


def _selection_order(row) -> tuple[int, float]:
    """SPEC §7 restated: viable by fitness (best first), then non-viable, then failed."""
    status, fitness = row[3], row[10]
    if status == "failed":
        return (2, 0.0)
    if status == "nonviable":
        return (1, 0.0)
    return (0, -float.fromhex(fitness))


def test_generation_boundaries_hold_the_mu_best_with_novelty_recorded(reference):
    mu = TINY["evolution"]["mu"]
    for data in reference.values():
        assert data["status"] == "done" and data["generation"] == 2
        for pop in data["populations"]:
            assert [rank for rank, *_ in pop] == list(range(mu))
            assert all(nov is not None for _, _, nov, _ in pop)
        # Every individual entered the archive in its birth generation.
        assert [k for k, _ in data["archive"]] == sorted(data["individuals"])
        assert all(k[0] == g for k, g in data["archive"])
    novelty_run = reference[("lamarck", True, 3)]
    plain_run = reference[("lamarck", False, 3)]
    assert all(comb is not None for pop in novelty_run["populations"] for *_, comb in pop)
    assert all(comb is None for pop in plain_run["populations"] for *_, comb in pop)
    # Without novelty, P_g is the mu best of P_(g-1) and O_g by locomotion, ties by lower key.
    inds = plain_run["individuals"]
    for g in (1, 2):
        prev = [key for _, key, _, _ in plain_run["populations"][g - 1]]
        cands = prev + [k for k in inds if k[0] == g]
        best = sorted(cands, key=lambda k: (*_selection_order(inds[k]), k))[:mu]
        assert [key for _, key, _, _ in plain_run["populations"][g]] == best


@pytest.mark.parametrize("covariance", ["none", pytest.param("parents", marks=pytest.mark.slow)])
def test_pruning_covariances_changes_nothing_a_run_computes(tmp_path, reference, covariance):
    path = tmp_path / f"{covariance}.db"
    make_store(path, overrides={"store": {"covariance": covariance}})
    drive(path)
    with Store.open(path, readonly=True) as st:
        kept = st.query("SELECT COUNT(*) FROM cma_state WHERE cov IS NOT NULL").rows[0][0]
        total = st.count_rows()["cma_state"]
    assert kept < total  # something was pruned ...
    got = snapshot(path, states=False)
    ref = {k: {f: v for f, v in d.items() if f != "cma"} for k, d in reference.items()}
    assert got == ref  # ... and inheritance still read every donor's state


def test_one_open_store_writes_each_experiments_covariances_with_its_codec(tmp_path):
    path = tmp_path / "codec.db"
    (compact,) = make_store(path, conditions=(("lamarck", False, 1),))
    dense = config_from_mapping({**TINY, "store": {"codec": "dense-f64"}}, "test")
    with Store.open(path) as st:
        exp = st.create_experiment("dense", dense.to_dict())
        other = st.create_run(exp.id, "lamarck", False, 1).id
    outcomes = drive(path)
    assert {o.status for o in outcomes} == {"done"}
    with Store.open(path, readonly=True) as st:
        rows = st.query(
            "SELECT i.run_id, c.phase, c.cov_codec FROM cma_state c "
            "JOIN individual i ON i.id = c.individual_id"
        ).rows
    finals = {run: {c for r, p, c in rows if r == run and p == "final"} for run in (compact, other)}
    assert finals[other] == {"dense-f64"}
    assert finals[compact] and finals[compact] <= {"lowrank-f32", "triu-q10-zlib"}
    starts = {c for r, p, c in rows if r == other and p == "start"}
    assert starts <= {"identity", "inherited", "dense-f64"}


def test_lamarckian_offspring_start_from_their_donors_stored_final_state(reference_store):
    with Store.open(reference_store, readonly=True) as st:
        cfg = config_from_json(st.get_experiment("tiny").config)
        jv = cfg.episode.joint_velocity_inputs
        for run in st.list_runs():
            assert run.inheritance.value == "lamarck"
            carried = 0
            for ind in st.individuals(run.id):
                start = st.get_cma_state(ind.id, "start")
                if ind.status.value != "ok":
                    assert start is None
                    continue
                if ind.generation == 0:  # the initial population: the default start
                    assert not start.mean.any() and start.sigma == cfg.learning.sigma0
                    continue
                links = st.parents(ind.id)
                (donor_link,) = [p for p in links if p.donor]
                # A crossover child's donor is the parent nearer in tree edit distance.
                assert all(donor_link.tree_edit_distance <= p.tree_edit_distance for p in links)
                donor = st.get_individual(donor_link.parent_id)
                final = st.get_cma_state(donor.id, "final") if donor.status.value == "ok" else None
                want = inherit(
                    Body.from_json(ind.genotype),
                    Body.from_json(donor.genotype),
                    final,
                    mode="lamarck",
                    sigma0=cfg.learning.sigma0,
                    joint_velocity_inputs=jv,
                )
                np.testing.assert_array_equal(start.mean, want.mean)
                assert start.sigma == want.sigma
                np.testing.assert_allclose(start.cov, want.cov, rtol=0, atol=1e-6)
                carried += bool(final is not None and start.mean.any())
            # The donors' learned means really reached their offspring.
            assert carried > 0, f"run {run.id}: no offspring inherited a learned mean"
