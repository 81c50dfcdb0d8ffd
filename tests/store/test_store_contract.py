"""The Store contract, on a SQLite file and in memory: what goes in comes back out."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from store_family import N_PARAMS, POPULATIONS, TREE, build_family, state

from lamarckctl.errors import ConfigError, RunStateError, StoreError
from lamarckctl.learn.state import default_state
from lamarckctl.store import (
    DEFAULT_COV_CODEC,
    DESCRIPTOR_COLUMNS,
    IndividualStatus,
    Inheritance,
    LearningCurve,
    NewIndividual,
    NewParentLink,
    Origin,
    PopulationEntry,
    Role,
    RunStatus,
    Store,
    cov_tolerance,
)


def _individual(run_id: int, generation: int = 0, slot: int = 0, **kw: object) -> NewIndividual:
    base: dict[str, object] = dict(
        run_id=run_id,
        generation=generation,
        slot=slot,
        origin="init",
        genotype='{"type":"core"}',
        genotype_hash="h",
        n_modules=1,
        n_hinges=0,
        n_params=0,
        descriptors=[0.0] * 8,
        viable=False,
        status="nonviable",
        fitness=0.0,
    )
    base.update(kw)
    return NewIndividual(**base)  # type: ignore[arg-type]


@pytest.fixture
def run_id(store: Store) -> int:
    exp = store.create_experiment("e", {"seed": 1})
    return store.create_run(exp.id, "lamarck", True, 0).id


# -- experiments and runs --------------------------------------------------------------------------
def test_experiment_round_trip(store: Store, clock) -> None:
    config = {"evolution": {"mu": 30, "lambda": 30}, "novelty": True, "name": "ünïcode"}
    exp = store.create_experiment("paper", config, {"lamarckctl": "0.1.0", "numpy": "2.0"})
    again = store.get_experiment("paper")
    assert again == store.get_experiment(exp.id) == exp
    assert again.config == config
    assert again.versions["numpy"] == "2.0" and again.versions["mujoco"] is None
    assert again.created_at == clock.now
    assert [e.name for e in store.list_experiments()] == ["paper"]


def test_experiment_records_installed_versions_by_default(store: Store) -> None:
    exp = store.create_experiment("v", {})
    assert exp.versions["lamarckctl"] == "0.1.0"
    assert exp.versions["numpy"] == np.__version__


def test_experiment_name_is_unique_and_config_must_be_json(store: Store) -> None:
    store.create_experiment("x", {})
    with pytest.raises(ConfigError, match="already exists"):
        store.create_experiment("x", {})
    with pytest.raises(ConfigError, match="plain JSON"):
        store.create_experiment("y", {"a": object()})
    with pytest.raises(ConfigError, match="unknown version keys"):
        store.create_experiment("z", {}, {"rust": "1"})
    with pytest.raises(StoreError, match="no experiment 'nope'"):
        store.get_experiment("nope")


def test_runs_seeds_and_listing(store: Store) -> None:
    exp = store.create_experiment("e", {})
    r0 = store.create_run(exp.id, "darwin", False, 0)
    store.create_run(exp.id, Inheritance.DARWIN, False, 2)
    r3 = store.create_run(exp.id, "lamarck", True, 0)
    assert r0.status is RunStatus.CREATED and r0.current_generation is None
    assert r3.condition.label == "lamarck,novelty" and r0.condition.label == "darwin,no-novelty"
    assert store.next_unused_seed(exp.id, "darwin", False) == 1
    assert store.next_unused_seed(exp.id, "darwin", False, start=2) == 3
    assert store.next_unused_seed(exp.id, "lamarck", True) == 1
    assert store.next_unused_seed(exp.id, "lamarck", False) == 0
    with pytest.raises(StoreError, match="already has a darwin,no-novelty run with seed 0"):
        store.create_run(exp.id, "darwin", False, 0)
    with pytest.raises(ConfigError, match="must be one of darwin, lamarck, lamarck-mean"):
        store.create_run(exp.id, "baldwin", False, 5)
    assert [r.id for r in store.list_runs(exp.id)] == [1, 2, 3]
    # The modes beyond the paper are runs like the others (and fit the column).
    mode = store.create_run(exp.id, "lamarck-scaled", True, 0)
    assert store.get_run(mode.id).inheritance.value == "lamarck-scaled"
    assert store.next_unused_seed(exp.id, "lamarck-scaled", True) == 1
    assert [r.id for r in store.list_runs(exp.id)] == [1, 2, 3, mode.id]
    assert store.list_runs(status="running") == []
    assert store.get_run(r3.id) == r3
    with pytest.raises(StoreError, match="no run with id 99"):
        store.get_run(99)


def test_claim_heartbeat_and_release(store: Store, run_id: int, clock) -> None:
    run = store.claim_run(run_id, "hostA", 11, stale_after_s=60)
    assert run.status is RunStatus.RUNNING and run.started_at == clock.now
    clock.advance(30)
    store.heartbeat(run_id)
    assert store.get_run(run_id).heartbeat_at == clock.now
    # A second driver (another Store on the same data) is refused while the first is alive.
    other = copy.copy(store)
    other._claims = {}
    clock.advance(59)
    with pytest.raises(RunStateError, match="being driven by hostA pid 11"):
        other.claim_run(run_id, "hostB", 22, stale_after_s=60)
    # ... and takes over once the heartbeat is stale; the first driver then learns it lost it.
    clock.advance(2)
    other.claim_run(run_id, "hostB", 22, stale_after_s=60)
    with pytest.raises(RunStateError, match="no longer held by this driver"):
        store.heartbeat(run_id)
    with pytest.raises(RunStateError, match="no longer held"):
        store.add_individual(_individual(run_id))
    done = other.release_run(run_id, "done")
    assert done.status is RunStatus.DONE and done.finished_at == clock.now
    with pytest.raises(RunStateError, match="is done"):
        other.claim_run(run_id, "hostB", 22)


def test_claim_rules(store: Store, run_id: int) -> None:
    with pytest.raises(RunStateError, match="not claimed by this driver"):
        store.heartbeat(run_id)
    store.claim_run(run_id, "h", 1)
    store.claim_run(run_id, "h", 1)  # the same driver may claim again
    with pytest.raises(RunStateError, match="interrupted, done or failed"):
        store.release_run(run_id, "created")
    assert store.release_run(run_id, "interrupted", "ctrl-c").message == "ctrl-c"
    with pytest.raises(RunStateError, match="claims it"):
        store.set_run_status(run_id, "running")
    assert store.set_run_status(run_id, "failed", "boom").status is RunStatus.FAILED
    assert store.claim_run(run_id, "h2", 2).status is RunStatus.RUNNING  # failed runs resume


# -- individuals -----------------------------------------------------------------------------------
def test_individual_round_trip_with_arrays(store: Store, run_id: int, clock) -> None:
    start, final = default_state(N_PARAMS), state(5, 50)
    params = np.random.default_rng(1).normal(size=N_PARAMS)
    curve = LearningCurve(best=[0.1, 0.3, float("nan")], mean=[0.0, 0.2, 0.25])
    new = _individual(
        run_id,
        slot=3,
        n_params=N_PARAMS,
        n_hinges=4,
        n_modules=5,
        viable=True,
        status="ok",
        descriptors={k: i / 10 for i, k in enumerate(DESCRIPTOR_COLUMNS)},
        initial_fitness=-0.01,
        fitness=1.25,
        contacts=7,
        height_penalty=0.02,
        wall_s=12.5,
        start_state=start,
        final_state=final,
        curve=curve,
        best_params=params,
    )
    iid = store.add_individual(new)
    rec = store.get_individual(iid)
    assert (rec.run_id, rec.generation, rec.slot, rec.origin) == (run_id, 0, 3, Origin.INIT)
    assert rec.status is IndividualStatus.OK and rec.viable
    assert rec.descriptor_dict()["symmetry"] == 0.6 and len(rec.descriptors) == 8
    assert (rec.initial_fitness, rec.fitness, rec.contacts, rec.wall_s) == (-0.01, 1.25, 7, 12.5)
    assert rec.created_at == clock.now
    assert rec.genotype_dict() == {"type": "core"}
    back = store.get_cma_state(iid, "final")
    assert back is not None
    # Mean, sigma and paths exact; C within the codec's tolerance and exactly symmetric.
    assert np.array_equal(back.mean, final.mean) and back.sigma == final.sigma
    assert np.array_equal(back.p_sigma, final.p_sigma) and np.array_equal(back.p_c, final.p_c)
    assert back.generation == 50 and back.rng_state == final.rng_state
    assert np.abs(back.cov - final.cov).max() <= cov_tolerance(final.cov, DEFAULT_COV_CODEC)
    assert np.array_equal(back.cov, back.cov.T)
    assert store.get_cma_state(iid, "start").equals(start)  # identity survives exactly
    assert np.array_equal(store.best_params(iid), params)
    lc = store.learning_curve(iid)
    assert lc is not None and np.array_equal(lc.mean, curve.mean)
    assert np.isnan(lc.best[2]) and list(lc.best[:2]) == [0.1, 0.3]


def test_generator_state_continues_the_same_stream(store: Store, run_id: int) -> None:
    rng = np.random.default_rng(42)
    rng.normal(size=3)
    st = state(1, 2)
    st = type(st)(**{**st.__dict__, "rng_state": rng.bit_generator.state})
    iid = store.add_individual(
        _individual(run_id, n_params=N_PARAMS, viable=True, status="ok", final_state=st)
    )
    back = store.get_cma_state(iid)
    assert back is not None and back.rng_state is not None
    resumed = np.random.default_rng()
    resumed.bit_generator.state = back.rng_state
    assert np.array_equal(resumed.normal(size=5), rng.normal(size=5))


def test_nonviable_individual_has_no_arrays(store: Store, run_id: int) -> None:
    iid = store.add_individual(_individual(run_id))
    assert store.get_cma_state(iid, "start") is None
    assert store.best_params(iid) is None and store.learning_curve(iid) is None
    assert store.parents(iid) == [] and store.donor(iid) is None
    with pytest.raises(StoreError, match="no individual with id 999"):
        store.best_params(999)


def test_a_descriptor_value_is_stored_by_name(store: Store, run_id: int) -> None:
    from lamarckctl.body import DESCRIPTOR_NAMES, descriptors, example

    assert DESCRIPTOR_COLUMNS == DESCRIPTOR_NAMES
    d = descriptors(example("spider"))
    iid = store.add_individual(_individual(run_id, descriptors=d))
    stored = store.get_individual(iid).descriptor_dict()
    assert stored == d.as_dict()
    assert stored["branching"] == pytest.approx(1 / 3) and stored["size"] == pytest.approx(17 / 25)
    row = store.query("SELECT branching, size FROM individual WHERE id = ?", [iid]).rows[0]
    assert tuple(row) == pytest.approx((1 / 3, 17 / 25))


def test_individual_checks(store: Store, run_id: int) -> None:
    a = store.add_individual(_individual(run_id))
    with pytest.raises(StoreError, match="already has individual"):
        store.add_individual(_individual(run_id))
    with pytest.raises(StoreError, match="needs parent roles"):
        store.add_individual(_individual(run_id, 1, 0, origin="mutation"))
    with pytest.raises(StoreError, match="is not an individual of run"):
        store.add_individual(
            _individual(
                run_id, 1, 0, origin="mutation", parents=[NewParentLink(77, "mutation", True)]
            )
        )
    with pytest.raises(StoreError, match="must be marked as the donor"):
        store.add_individual(
            _individual(
                run_id, 1, 0, origin="mutation", parents=[NewParentLink(a, "mutation", False)]
            )
        )
    with pytest.raises(StoreError, match="best_params has shape"):
        store.add_individual(_individual(run_id, 0, 1, n_params=3, best_params=np.zeros(4)))
    with pytest.raises(StoreError, match="dimension 6, not 3"):
        store.add_individual(_individual(run_id, 0, 1, n_params=3, final_state=state(0, 0)))
    with pytest.raises(ValueError, match="expected 8 values"):
        _individual(run_id, descriptors=[0.0] * 7)
    assert len(store.individuals(run_id)) == 1


def test_failed_individual_keeps_reason_and_nan_fitness_is_null(store: Store, run_id: int) -> None:
    iid = store.add_individual(
        _individual(run_id, status="failed", reason="NaN state at step 42", fitness=float("nan"))
    )
    rec = store.get_individual(iid)
    assert rec.status is IndividualStatus.FAILED and rec.reason == "NaN state at step 42"
    assert rec.fitness is None


# -- generations -----------------------------------------------------------------------------------
def test_family_populations_archive_and_parents(store: Store) -> None:
    fam = build_family(store)
    run = fam.run_ids[0]
    ids = fam.ids[run]
    assert store.last_complete_generation(run) == 2
    assert [e.individual_id for e in store.population(run, 1)] == [ids[n] for n in POPULATIONS[1]]
    assert [e.individual_id for e in store.population(run)] == [ids[n] for n in POPULATIONS[2]]
    assert [e.rank for e in store.population(run, 0)] == [0, 1, 2, 3]
    assert [a.individual_id for a in store.archive(run)] == sorted(ids.values())
    assert store.archive(run)[0].descriptors[0] == pytest.approx(0.1)
    born1 = store.individuals(run, generation=1)
    assert [(i.slot, i.id) for i in born1] == [(0, ids["E"]), (1, ids["F"]), (2, ids["G"])]
    links = store.parents(ids["J"])
    assert [(link.parent_id, link.role, link.donor) for link in links] == [
        (ids["F"], Role.CROSSOVER_A, True),
        (ids["F"], Role.CROSSOVER_B, False),
    ]
    assert store.donor(ids["H"]) == ids["F"]
    assert {c.child_id for c in store.children(ids["A"])} == {ids["F"], ids["G"]}
    assert len(store.individuals(run)) == len(TREE)


def test_commit_generation_rules(store: Store, run_id: int) -> None:
    a = store.add_individual(_individual(run_id))
    b = store.add_individual(_individual(run_id, 1, 0))
    with pytest.raises(RunStateError, match="next one to commit is 0"):
        store.commit_generation(run_id, 1, [PopulationEntry(a, 0)])
    with pytest.raises(StoreError, match="born by generation 0"):
        store.commit_generation(run_id, 0, [PopulationEntry(a, 0), PopulationEntry(b, 1)])
    with pytest.raises(StoreError, match="share a rank"):
        store.commit_generation(run_id, 0, [PopulationEntry(a, 0), PopulationEntry(b, 0)])
    with pytest.raises(StoreError, match="empty"):
        store.commit_generation(run_id, 0, [])
    assert store.population(run_id) == [] and store.last_complete_generation(run_id) is None
    store.commit_generation(run_id, 0, [PopulationEntry(a, 0, 0.5, 0.0)], archive=[a])
    with pytest.raises(StoreError, match="already in the archive"):
        store.commit_generation(run_id, 1, [PopulationEntry(b, 0)], archive=[a])
    assert store.last_complete_generation(run_id) == 0  # the failed commit left nothing
    store.commit_generation(run_id, 1, [PopulationEntry(b, 0), PopulationEntry(a, 1)])
    assert store.get_run(run_id).current_generation == 1
    assert store.population(run_id, 0) == [PopulationEntry(a, 0, 0.5, 0.0)]


@pytest.mark.parametrize(
    ("policy", "kept"),
    [
        ("all", set(TREE) - {"D"}),
        # Not in P_2 and never a donor: C, G and J (A, E, F were donors; H, E, I, B are in P_2).
        ("parents", set(TREE) - {"C", "D", "G", "J"}),
        ("none", set(POPULATIONS[2])),
    ],
)
def test_prune_covariances(store: Store, policy: str, kept: set[str]) -> None:
    fam = build_family(store)
    run = fam.run_ids[0]
    ids = fam.ids[run]
    pruned = store.prune_covariances(run, policy)
    viable = set(TREE) - {"D"}
    assert pruned == 2 * len(viable - kept)
    for name in viable:
        if name in kept:
            assert store.get_cma_state(ids[name], "final") is not None
        else:
            with pytest.raises(StoreError, match="was pruned"):
                store.get_cma_state(ids[name], "final")
    # The other run is untouched.
    other = fam.ids[fam.run_ids[1]]
    assert store.get_cma_state(other["C"], "final") is not None
    with pytest.raises(ConfigError, match="all, parents or none"):
        store.prune_covariances(run, "some")


def test_generation_stats_and_lineage_methods(store: Store) -> None:
    fam = build_family(store)
    run = fam.run_ids[0]
    ids = fam.ids[run]
    stats = store.generation_stats(run)
    assert [s.generation for s in stats] == [0, 1, 2]
    assert stats[0].mean_parent_distance is None
    assert stats[1].mean_fitness == pytest.approx((2.5 + 2.0 + 1.5 + 1.0) / 4)
    assert stats[2].max_fitness == pytest.approx(3.0)
    assert stats[1].mean_parent_distance == pytest.approx((0.10 + 0.05 + 0.30) / 3)
    assert stats[2].mean_parent_distance == pytest.approx((0.15 + 0.05 + 0.0) / 3)
    assert [(e.ancestor_id, e.depth) for e in store.lineage(ids["H"])] == [
        (ids["E"], 1),
        (ids["F"], 1),
        (ids["A"], 2),
        (ids["B"], 2),
    ]


# -- SQL and read-only -----------------------------------------------------------------------------
def test_query_binds_parameters_and_refuses_writes(store: Store, run_id: int) -> None:
    store.add_individual(_individual(run_id, fitness=2.0))
    res = store.query("SELECT id, fitness FROM individual WHERE fitness > :f", {"f": 1.0})
    assert res.columns == ("id", "fitness") and res.rows == ((1, 2.0),)
    for sql in (
        "DELETE FROM individual",
        "UPDATE run SET seed = 5",
        "INSERT INTO experiment (name) VALUES ('x')",
        "DROP TABLE run",
        "CREATE TABLE t (x)",
        "PRAGMA journal_mode = DELETE",
        "ATTACH DATABASE ':memory:' AS other",
        "WITH x AS (SELECT 1) DELETE FROM run",
    ):
        with pytest.raises(StoreError, match="read-only"):
            store.query(sql)
    with pytest.raises(StoreError, match="exactly one SQL statement"):
        store.query("SELECT 1; SELECT 2")
    with pytest.raises(StoreError, match="no such table"):
        store.query("SELECT * FROM nope")
    # The store still writes normally afterwards (query_only was lifted).
    store.add_individual(_individual(run_id, slot=1))
    assert store.query("SELECT count(*) FROM individual").rows == ((2,),)
    assert store.query("PRAGMA table_info(run)").rows[0][1] == "id"


def test_query_runs_table_valued_functions_and_still_refuses_writes(
    store: Store, run_id: int
) -> None:
    store.add_individual(_individual(run_id, fitness=2.0))
    # Twice: SQLite asks the authorizer about the schema table only at a connection's first use.
    for _ in range(2):
        assert store.query("SELECT value FROM json_each('[3, 4]')").rows == ((3,), (4,))
        cols = store.query("SELECT name FROM pragma_table_info('run') WHERE name = 'seed'")
        assert cols.rows == (("seed",),)
    with pytest.raises(StoreError, match="read-only"):
        store.query("DELETE FROM individual")
    with pytest.raises(StoreError, match="pragma user_version = 7"):
        store.query("PRAGMA user_version = 7")
    assert store.query("SELECT count(*) FROM individual").rows == ((1,),)
    store.add_individual(_individual(run_id, slot=1))  # query_only was lifted again
    assert store.query("SELECT count(*) FROM individual").rows == ((2,),)


def test_readonly_store_refuses_writes(tmp_path) -> None:
    path = tmp_path / "s.db"
    with Store.open(path, create=True) as st:
        st.create_experiment("e", {})
    before = path.read_bytes()
    with Store.open(path, readonly=True) as ro:
        assert ro.get_experiment("e").name == "e"
        with pytest.raises(StoreError, match="open read-only"):
            ro.create_experiment("f", {})
        with pytest.raises(StoreError, match="read-only"):
            ro.query("DELETE FROM experiment")
    assert path.read_bytes() == before
