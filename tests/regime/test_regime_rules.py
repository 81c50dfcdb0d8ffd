"""The authors' code as a regime: each rule's pure function, and the presets that select them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lamarckctl.body.examples import example
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.config import ExperimentConfig, LearningSettings, load_config
from lamarckctl.evolve.generation import Candidate, SurvivorSettings, close_generation
from lamarckctl.evolve.inheritance import correspondence, inherit
from lamarckctl.evolve.lineage import adapt, first_candidate
from lamarckctl.evolve.novelty import novelty_scores
from lamarckctl.evolve.positional import code_input_rows, positional_correspondence
from lamarckctl.evolve.selection import Key, Standing
from lamarckctl.learn.loop import learn
from lamarckctl.learn.state import default_state
from lamarckctl.presets import PRESETS
from lamarckctl.regime import CODE_RULES, code_overrides
from lamarckctl.sim.fitness import height_penalty, settle_targets


def _flat(cfg: ExperimentConfig) -> dict:
    return {f"{s}.{k}": v for s, keys in cfg.to_dict().items() for k, v in keys.items()}


# -- the keys and presets ----------------------------------------------------------------------
def test_every_rule_is_a_key_whose_default_is_the_paper_text():
    defaults = _flat(ExperimentConfig())
    for rule in CODE_RULES:
        assert rule.key in defaults, rule.key
        assert defaults[rule.key] != rule.value, f"{rule.key}: the code's value is the default"


@pytest.mark.parametrize(
    ("code", "counts"), [("code", "paper"), ("replication-code", "replication")]
)
def test_the_code_presets_are_their_counts_with_every_rule(code, counts):
    a, b = _flat(load_config(preset=code)), _flat(load_config(preset=counts))
    changed = {k for k in a if a[k] != b[k]}
    rules = {r.key: r.value for r in CODE_RULES}
    if code == "replication-code":
        rules.pop("episode.settle_steps")  # a count: the replication's own stays
    assert changed == set(rules)
    assert all(a[k] == v for k, v in rules.items())


def test_the_test_code_preset_is_the_test_counts_with_the_rules():
    assert PRESETS["test-code"]["learning"]["budget"] == PRESETS["test"]["learning"]["budget"]
    assert load_config(preset="test-code").learning.first_candidate == "lineage"
    assert code_overrides(keep_counts=True)["episode"].get("settle_steps") is None


# -- learning ----------------------------------------------------------------------------------
@pytest.mark.parametrize(("n", "expected"), [(1780, 26), (2171, 27), (2556, 27)])
def test_the_log_popsize_is_pycmas_default(n, expected):
    assert LearningSettings(popsize_rule="log").popsize_for(n) == expected
    assert LearningSettings().popsize_for(n) == 20
    assert 4 + math.floor(3 * math.log(n)) == expected


def _quadratic(calls):
    def evaluate(x):
        calls.append(np.array(x))
        return -np.sum((np.asarray(x) - 0.3) ** 2, axis=1)

    return evaluate


@pytest.mark.parametrize("in_budget", [False, True])
def test_the_first_candidate_is_evaluated_first_and_counted_as_configured(in_budget):
    dim, first = 6, np.linspace(-1, 1, 6)
    calls: list[np.ndarray] = []
    res = learn(
        _quadratic(calls),
        default_state(dim, 0.5),
        rng=np.random.default_rng(1),
        budget=8,
        popsize=4,
        first=first,
        first_in_budget=in_budget,
    )
    expected_initial = -float(np.sum((first - 0.3) ** 2))
    assert res.initial_fitness == pytest.approx(expected_initial)
    np.testing.assert_array_equal(calls[0][0], first)
    assert res.start_state.mean.tolist() == [0.0] * dim  # the mean is kept apart
    if in_budget:
        assert len(calls) == 2 and calls[0].shape == (4, dim)  # candidate 0 of generation 1
        assert res.curve_best[0] >= expected_initial
    else:
        assert len(calls) == 3 and calls[0].shape == (1, dim)  # an extra evaluation
    assert res.n_evals == 8


def test_a_first_candidate_in_the_budget_is_told_to_cma_es():
    dim, first = 6, np.full(6, 0.3)  # the optimum: its weight pulls the new mean towards it
    runs = [
        learn(
            _quadratic([]),
            default_state(dim, 0.5),
            rng=np.random.default_rng(3),
            budget=4,
            popsize=4,
            first=first,
            first_in_budget=flag,
        )
        for flag in (False, True)
    ]
    assert not np.array_equal(runs[0].final_state.mean, runs[1].final_state.mean)
    np.testing.assert_array_equal(runs[1].best_params, first)
    assert runs[1].best_generation == 0


# -- first candidates --------------------------------------------------------------------------
def test_a_first_candidate_adapts_its_donors_vector_and_draws_the_rest():
    donor, child = example("spider"), example("gecko")
    d_donor = BrainLayout(donor.n_hinges, True).n_params
    source = np.arange(d_donor, dtype=float) + 5.0  # outside [-1, 1]: copies are recognisable
    out = adapt(child, donor, source, np.random.default_rng(0), joint_velocity_inputs=True)
    idx_c, idx_d = correspondence(child, donor, joint_velocity_inputs=True)
    np.testing.assert_array_equal(out[idx_c], source[idx_d])
    rest = np.setdiff1d(np.arange(out.size), idx_c)
    assert rest.size and np.all(np.abs(out[rest]) <= 1.0)
    fresh = first_candidate(child, np.random.default_rng(0), joint_velocity_inputs=True)
    assert fresh.shape == out.shape and np.all(np.abs(fresh) <= 1.0)
    np.testing.assert_array_equal(fresh[rest], out[rest])  # one draw for the whole vector


# -- inheritance -------------------------------------------------------------------------------
def test_positional_correspondence_is_an_index_prefix_in_the_codes_input_order():
    h_d, h_c = 5, 6
    assert code_input_rows(2, True).tolist() == [9, 10, 11, 12, 0, 1, 2, 3, 4, 5, 6, 7, 8]
    idx_c, idx_d = positional_correspondence(h_c, h_d, True)
    lay_c, lay_d = BrainLayout(h_c, True), BrainLayout(h_d, True)
    # Hidden layers map fully, the output bias by index.
    for layer in (1, 2):
        ws = lay_c.weight_slices[layer]
        assert np.isin(np.arange(ws.start, ws.stop), idx_c).all()
    assert lay_c.bias_slices[3].start + h_d - 1 in idx_c
    assert lay_c.bias_slices[3].start + h_d not in idx_c
    # Code row 5 of the child is its 6th angle; of the donor, its first velocity.
    pair = dict(zip(idx_c.tolist(), idx_d.tolist(), strict=True))
    child_row, donor_row = code_input_rows(h_c, True)[5], code_input_rows(h_d, True)[5]
    assert (child_row, donor_row) == (9 + 5, 9 + 5)
    assert pair[child_row * 32] == donor_row * 32
    # The body-state rows shift: the child's first body row is code row 12, the donor's 10.
    assert pair[0 * 32] == code_input_rows(h_d, True)[12] * 32
    assert len(idx_c) == len(set(idx_c.tolist())) and len(idx_d) == len(set(idx_d.tolist()))
    assert idx_c.max() < lay_c.n_params and idx_d.max() < lay_d.n_params


def test_the_correspondence_rule_changes_what_a_child_inherits():
    donor, child = example("spider"), example("gecko")
    d = BrainLayout(donor.n_hinges).n_params
    state = default_state(d, 0.3, mean=np.arange(d, dtype=float))
    sig = inherit(child, donor, state, mode="lamarck")
    pos = inherit(child, donor, state, mode="lamarck", rule="positional")
    assert not np.array_equal(sig.mean, pos.mean)
    idx_c, idx_d = positional_correspondence(child.n_hinges, donor.n_hinges)
    np.testing.assert_array_equal(pos.mean[idx_c], idx_d.astype(float))


def test_the_covariance_and_sigma_rules_of_inheritance():
    donor, child = example("spider"), example("gecko")
    d_d, d_c = BrainLayout(donor.n_hinges).n_params, BrainLayout(child.n_hinges).n_params
    cov = np.eye(d_d) * 2.0
    state = default_state(d_d, 0.3)
    state = type(state)(state.mean, 0.3, cov, state.p_sigma, state.p_c)
    mapped = inherit(child, donor, state, mode="lamarck")
    ident = inherit(child, donor, state, mode="lamarck", identity_cov=True, sigma_target=1.0)
    assert not np.array_equal(mapped.cov, np.eye(d_c))
    np.testing.assert_array_equal(ident.cov, np.eye(d_c))
    alpha = abs(d_c - d_d) / d_c
    assert mapped.sigma == pytest.approx((1 - alpha) * 0.3 + alpha * 0.5)
    assert ident.sigma == pytest.approx((1 - alpha) * 0.3 + alpha * 1.0)
    # A donor without a state: sigma 1.0 under the code's blend, sigma0 under the text's.
    assert inherit(child, None, None, mode="lamarck", sigma_target=1.0).sigma == 1.0
    assert inherit(child, None, None, mode="lamarck").sigma == 0.5


# -- episode -----------------------------------------------------------------------------------
def test_the_height_penalty_rules():
    assert height_penalty(0.11, 0.01) == 0.0  # a flat body pays nothing
    assert height_penalty(0.26, 0.16, "spawn") == 0.26  # the code: the whole spawn height
    assert height_penalty(0.20, 0.01, "spawn") == 0.0  # below 0.21 m
    assert height_penalty(0.20, 0.01) == pytest.approx(0.09)


def test_settle_targets_are_zero_or_the_fixed_generators():
    assert settle_targets(5, 0.0).tolist() == [0.0] * 5
    a, b = settle_targets(5, 0.1), settle_targets(5, 0.1)
    np.testing.assert_array_equal(a, b)
    assert np.all(a != 0) and np.std(settle_targets(2000, 0.1)) == pytest.approx(0.1, rel=0.1)


# -- novelty -----------------------------------------------------------------------------------
def test_the_distinct_archive_skips_clones_and_scores_one_when_alone():
    archive = np.array([[0.0, 0.0], [0.0, 0.0], [3.0, 4.0]])
    assert novelty_scores(archive, [0, 1], 1).tolist() == [0.0, 0.0]  # clones: 0
    assert novelty_scores(archive, [0, 1], 1, "distinct").tolist() == [5.0, 5.0]
    alone = np.array([[0.5, 0.5], [0.5, 0.5]])
    assert novelty_scores(alone, [0, 1], 1, "distinct").tolist() == [1.0, 1.0]


def _cand(gen, slot, fitness, desc, kept=None):
    return Candidate(Key(gen, slot), Standing.VIABLE, fitness, desc, kept)


@pytest.mark.parametrize("scope", ["all", "offspring"])
def test_under_offspring_scope_parents_keep_their_birth_scores(scope):
    parents = [
        _cand(0, 0, -0.2, (0.0, 0.0), (9.0, -1.8)),
        _cand(0, 1, -0.1, (1.0, 0.0), (7.0, -0.7)),
    ]
    offspring = [_cand(1, 0, -0.3, (0.0, 1.0))]
    settings = SurvivorSettings(mu=2, novelty=True, scope=scope)
    out = close_generation(parents, offspring, np.zeros((0, 2)), settings)
    by_key = {s.key: s for s in out.scores}
    if scope == "offspring":
        assert (by_key[Key(0, 0)].novelty, by_key[Key(0, 0)].combined) == (9.0, -1.8)
    else:
        assert by_key[Key(0, 0)].novelty == 1.0  # recomputed against the archive
    assert by_key[Key(1, 0)].novelty == 1.0


def test_the_settle_targets_and_spawn_rules_reach_the_episode():
    from lamarckctl.config import EpisodeSettings
    from lamarckctl.sim.episode import EpisodeRunner
    from lamarckctl.sim.reference import reference_episode

    body = example("gecko")
    text = EpisodeSettings(settle_steps=200, active_steps=300)
    code = text.model_copy(update={k: v for k, v in code_overrides(True)["episode"].items()})
    a, b = EpisodeRunner(body, text), EpisodeRunner(body, code)
    assert not np.array_equal(a.settled_state[: b.settled_state.size], b.settled_state)
    assert a.height_penalty == 0.0 and b.height_penalty >= 0.26
    params = np.random.default_rng(2).uniform(-1, 1, b.n_params)
    # The batched runner and the step-by-step reference agree under the code's rules too.
    assert b.evaluate(params).fitness[0] == reference_episode(body, params, code).fitness[0]


def test_a_config_stored_before_the_regime_keys_reads_as_the_paper_texts():
    import json
    import sqlite3
    from pathlib import Path

    from lamarckctl.config import config_from_json

    fixture = Path(__file__).resolve().parents[1] / "fixtures" / "store-0004.db"
    with sqlite3.connect(f"file:{fixture}?mode=ro", uri=True) as db:
        stored = json.loads(db.execute("SELECT config FROM experiment").fetchone()[0])
    assert "first_candidate" not in stored["learning"]
    cfg = _flat(config_from_json(stored))
    defaults = _flat(ExperimentConfig())
    assert all(
        cfg[r.key] == defaults[r.key]
        for r in CODE_RULES
        if r.key.split(".")[1] not in stored.get(r.section, {})
    )
