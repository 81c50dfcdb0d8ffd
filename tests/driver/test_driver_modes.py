"""The inheritance modes in the driver: each start is its mode's, read from the store; and the
distance modes keep what SPEC §11 promises (kill and resume, one or two workers)."""

from __future__ import annotations

import math
import signal

import numpy as np
import pytest
from drivertools import MODES, MODES_CONFIG, drive, make_store, snapshot
from test_driver_resume import _kill_at

from lamarckctl.body import Body
from lamarckctl.config import config_from_json
from lamarckctl.evolve import inherit, transfer_weight
from lamarckctl.store.api import Store
from lamarckctl.workers import ProcessWorkers


def _offspring_starts(st: Store, run):
    """(child, donor record, donor link, stored start) of each learned offspring of ``run``."""
    for ind in st.individuals(run.id):
        if ind.generation == 0 or ind.status.value != "ok":
            continue
        (link,) = [p for p in st.parents(ind.id) if p.donor]
        yield ind, st.get_individual(link.parent_id), link, st.get_cma_state(ind.id, "start")


def test_every_offspring_starts_as_its_mode_says_from_its_donors_stored_state(modes_store):
    seen = {"gated in": 0, "gated out": 0, "partial weight": 0}
    with Store.open(modes_store, readonly=True) as st:
        cfg = config_from_json(st.get_experiment("tiny").config)
        th, sc = cfg.inheritance.threshold, cfg.inheritance.scale
        for run in st.list_runs():
            mode = run.inheritance.value
            for ind, donor, link, start in _offspring_starts(st, run):
                final = st.get_cma_state(donor.id, "final") if donor.status.value == "ok" else None
                w = transfer_weight(mode, link.descriptor_distance, threshold=th, scale=sc)
                want = inherit(
                    Body.from_json(ind.genotype), Body.from_json(donor.genotype), final,
                    mode=mode, sigma0=cfg.learning.sigma0, distance=link.descriptor_distance,
                    threshold=th, scale=sc,
                )  # fmt: skip
                assert start.mean.tobytes() == want.mean.tobytes()
                assert start.sigma == want.sigma
                assert start.cov.tobytes() == want.cov.tobytes()  # rebuilt bit for bit
                if final is None:
                    continue
                if mode == "lamarck-gated":
                    inside = link.descriptor_distance <= th
                    seen["gated in" if inside else "gated out"] += 1
                    assert inside == bool(start.mean.any())
                else:
                    assert w == math.exp(-link.descriptor_distance / sc)
                    seen["partial weight"] += 0.0 < w < 1.0
    # The tiny runs exercise both sides of the gate and weights strictly between 0 and 1.
    assert all(seen.values()), seen


def test_the_stored_start_codecs_of_the_distance_modes(modes_store):
    with Store.open(modes_store, readonly=True) as st:
        codecs = st.query(
            "SELECT r.inheritance, c.cov_codec, COUNT(*) FROM cma_state AS c "
            "JOIN individual AS i ON i.id = c.individual_id JOIN run AS r ON r.id = i.run_id "
            "WHERE c.phase = 'start' GROUP BY r.inheritance, c.cov_codec"
        ).rows
    by_mode = {(inh, codec) for inh, codec, _ in codecs}
    # Gated out, or the initial population: the identity; gated in or weighted: the mapped C.
    assert by_mode == {
        ("lamarck-gated", "identity"),
        ("lamarck-gated", "inherited"),
        ("lamarck-scaled", "identity"),
        ("lamarck-scaled", "inherited"),
    }


@pytest.mark.parametrize(
    "kills",
    [
        # Mid-generation 1, some offspring (gated in, out, weighted) committed and some not.
        [("individual", 11)],
        # Inside a transaction, right after a boundary, and mid-generation again.
        pytest.param([("individual", 9), ("commit", 5), ("generation", 2)], marks=pytest.mark.slow),
    ],
)
def test_distance_modes_killed_and_resumed_equal_the_uninterrupted_runs(
    tmp_path, modes_reference, kills
):
    path = tmp_path / "killed.db"
    make_store(path, MODES, MODES_CONFIG)
    for point, n in kills:
        assert _kill_at(path, point, n) == -signal.SIGKILL
    with Store.open(path, readonly=True) as st:
        partial = st.count_rows()["individual"]
    assert 0 < partial < sum(len(r["individuals"]) for r in modes_reference.values())
    drive(path)
    assert snapshot(path) == modes_reference


@pytest.mark.slow
def test_distance_modes_with_two_process_workers_equal_one_inline_worker(tmp_path, modes_reference):
    path = tmp_path / "pool.db"
    make_store(path, MODES, MODES_CONFIG)
    outcomes = drive(path, workers=ProcessWorkers(2))
    assert {o.status for o in outcomes} == {"done"}
    assert snapshot(path) == modes_reference


def test_lamarck_best_and_mean_start_from_their_donors_best_parameters_and_identity(tmp_path):
    path = tmp_path / "best.db"
    make_store(path, (("lamarck-best", False, 4), ("lamarck-mean", True, 4)))
    drive(path)
    with Store.open(path, readonly=True) as st:
        cfg = config_from_json(st.get_experiment("tiny").config)
        carried = {"lamarck-best": 0, "lamarck-mean": 0, "best is not the final mean": 0}
        for run in st.list_runs():
            mode = run.inheritance.value
            for ind, donor, _link, start in _offspring_starts(st, run):
                if donor.status.value != "ok":
                    continue
                final = st.get_cma_state(donor.id, "final")
                best = st.best_params(donor.id)
                want = inherit(
                    Body.from_json(ind.genotype), Body.from_json(donor.genotype), final,
                    mode=mode, sigma0=cfg.learning.sigma0, best_params=best,
                )  # fmt: skip
                assert start.mean.tobytes() == want.mean.tobytes() and start.sigma == want.sigma
                assert start.cov.tobytes() == want.cov.tobytes()
                if mode == "lamarck-mean":
                    assert np.array_equal(start.cov, np.eye(start.dim))
                else:
                    assert not np.array_equal(start.cov, np.eye(start.dim))
                    final_mean = inherit(
                        Body.from_json(ind.genotype), Body.from_json(donor.genotype), final,
                        mode="lamarck", sigma0=cfg.learning.sigma0,
                    ).mean  # fmt: skip
                    carried["best is not the final mean"] += not np.array_equal(
                        start.mean, final_mean
                    )
                carried[mode] += bool(start.mean.any())
        assert all(carried.values()), carried
