"""Tiny runs under the authors' code's rules: every key reaches what the store holds.

Each check recomputes, from the store alone, what a rule says an individual started from, so it
fails if the driver or a worker ignored that key (the paper text's rule gives other numbers).
"""

from __future__ import annotations

import math

import numpy as np
from coderuns import code_config as _config

from lamarckctl.body.tree import Body
from lamarckctl.driver.lineage import Lineage
from lamarckctl.driver.run_loop import RunLoop
from lamarckctl.evolve.inheritance import inherit
from lamarckctl.evolve.selection import Key
from lamarckctl.sim.episode import EpisodeRunner
from lamarckctl.store.api import Store
from lamarckctl.workers.lifetime import learn_body


def _runs(st: Store) -> dict[str, object]:
    return {r.inheritance.value: r for r in st.list_runs()}


def test_every_initial_fitness_is_the_lineages_first_candidate(code_store):
    """first_candidate, the episode rules and resume: a fresh walk of the store gives the same."""
    cfg = _config()
    with Store.open(code_store, readonly=True) as st:
        checked = 0
        for run in st.list_runs():
            lineage = Lineage(st, run.seed, run.inheritance.value, cfg)  # nothing remembered
            for rec in st.individuals(run.id):
                if rec.status.value != "ok":
                    continue
                first = lineage.of(rec)
                runner = EpisodeRunner(Body.from_json(rec.genotype), cfg.episode)
                assert runner.evaluate(first).fitness[0] == rec.initial_fitness
                zero = runner.evaluate(np.zeros_like(first)).fitness[0]
                assert zero != rec.initial_fitness  # not the mean-0 start of the paper text
                assert rec.height_penalty >= 0.26  # the spawn rule at 0.16 m clearance
                checked += 1
        assert checked >= 12


def test_learning_counts_the_first_candidate_and_sizes_the_population_by_p(code_store):
    cfg = _config()
    with Store.open(code_store, readonly=True) as st:
        run = _runs(st)["darwin"]
        rec = next(r for r in st.individuals(run.id, generation=2) if r.status.value == "ok")
        curve = st.learning_curve(rec.id)
        assert len(curve.best) == math.ceil(30 / cfg.learning.popsize_for(rec.n_params)) == 2
        first = Lineage(st, run.seed, "darwin", cfg).of(rec)
        start = st.get_cma_state(rec.id, "start")
        body, key = Body.from_json(rec.genotype), Key(rec.generation, rec.slot)
        args = (body, cfg.learning, cfg.episode, run.seed, key)
        replay = learn_body(*args, start, first=first).result
        np.testing.assert_array_equal(replay.curve_best, curve.best)
        outside = cfg.learning.model_copy(update={"first_in_budget": False})
        other = learn_body(body, outside, cfg.episode, run.seed, key, start, first=first).result
        assert not np.array_equal(other.curve_mean, curve.mean)


def test_lamarckian_starts_follow_the_codes_inheritance(code_store):
    """covariance, sigma_blend, correspondence and precision, from the donor's stored final."""
    cfg = _config()
    with Store.open(code_store, readonly=True) as st:
        run = _runs(st)["lamarck"]
        inherited = without = 0
        for rec in st.individuals(run.id):
            if rec.generation == 0 or rec.status.value != "ok":
                continue
            assert {c.codec for c in st.cma_storage(rec.id) if c.phase.value == "start"} == {
                "identity"
            }
            start = st.get_cma_state(rec.id, "start")
            donor = st.get_individual(st.donor(rec.id))
            if donor.status.value != "ok":
                assert start.sigma == 1.0 and not start.mean.any()
                without += 1
                continue
            final = st.get_cma_state(donor.id, "final")
            rounded = type(final)(
                final.mean.astype(np.float16).astype(float),
                float(np.float16(final.sigma)),
                final.cov,
                final.p_sigma,
                final.p_c,
            )
            want = inherit(
                Body.from_json(rec.genotype),
                Body.from_json(donor.genotype),
                rounded,
                mode="lamarck",
                sigma0=cfg.learning.sigma0,
                joint_velocity_inputs=True,
                rule="positional",
                identity_cov=True,
                sigma_target=1.0,
            )
            np.testing.assert_array_equal(start.mean, want.mean)
            assert start.sigma == want.sigma
            assert not np.array_equal(start.mean, final.mean[: start.dim])  # it was mapped
            inherited += 1
        assert inherited >= 4, (inherited, without)


def test_parents_keep_the_novelty_of_their_birth(code_store):
    with Store.open(code_store, readonly=True) as st:
        run = _runs(st)["darwin"]
        kept = 0
        for g in range(1, 4):
            before = {e.individual_id: e for e in st.population(run.id, g - 1)}
            for e in st.population(run.id, g):
                if e.individual_id in before:
                    old = before[e.individual_id]
                    assert (e.novelty, e.combined_fitness) == (old.novelty, old.combined_fitness)
                    kept += 1
        assert kept > 0


def test_the_run_loop_reads_the_novelty_rules_from_the_config(code_store):
    with Store.open(code_store, readonly=True) as st:
        run = _runs(st)["darwin"]
        loop = RunLoop(st, run, _config())
        assert (loop._selection.scope, loop._selection.archive) == ("offspring", "distinct")
