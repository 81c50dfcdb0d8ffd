"""Closing a generation without a store: selection order, novelty, the non-viable rule."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.body.examples import example
from lamarckctl.evolve import (
    Candidate,
    Key,
    Standing,
    SurvivorSettings,
    close_generation,
    contestant,
    make_offspring,
    novelty_scores,
)

V, N, F = Standing.VIABLE, Standing.NONVIABLE, Standing.FAILED


def _cand(gen: int, slot: int, standing: Standing, fitness: float | None, d: float) -> Candidate:
    # Distinct descriptor vectors along one axis, so novelty is easy to reason about.
    return Candidate(Key(gen, slot), standing, fitness, (d,) + (0.0,) * 7)


def _keys(outcome) -> list[tuple[int, int]]:
    return [tuple(s.key) for s in outcome.survivors]


NEGATIVE_WORLD = (
    [
        _cand(0, 0, V, -0.30, 0.0),
        _cand(0, 1, N, 0.0, 0.2),
        _cand(0, 2, V, -0.05, 0.5),
    ],
    [
        _cand(1, 0, N, 0.0, 0.9),
        _cand(1, 1, V, -0.50, 0.7),
        _cand(1, 2, F, None, 0.3),
    ],
)


@pytest.mark.parametrize("novelty", [False, True])
def test_viable_bodies_with_negative_fitness_outrank_nonviable_ones(novelty):
    parents, offspring = NEGATIVE_WORLD
    cfg = SurvivorSettings(mu=4, novelty=novelty)
    out = close_generation(parents, offspring, np.empty((0, 8)), cfg)
    keys = _keys(out)
    # The three viable ones first (whatever their negative fitness), then a non-viable one.
    assert set(keys[:3]) == {(0, 0), (0, 2), (1, 1)}
    assert keys[3] in {(0, 1), (1, 0)}
    if not novelty:
        assert keys[:3] == [(0, 2), (0, 0), (1, 1)]  # by locomotion fitness
    else:
        # By locomotion × novelty, computed independently here.
        combined = {s.key: s.combined for s in out.scores}
        viable = sorted(((0, 0), (0, 2), (1, 1)), key=lambda k: -combined[Key(*k)])
        assert keys[:3] == viable
    # Ties between the two non-viable ones (both 0 or 0 × novelty): the lower key.
    assert keys[3] == (0, 1)


@pytest.mark.parametrize("novelty", [False, True])
def test_the_literal_rule_lets_zero_beat_negative_fitness(novelty):
    parents, offspring = NEGATIVE_WORLD
    cfg = SurvivorSettings(mu=4, novelty=novelty, nonviable="zero")
    keys = _keys(close_generation(parents, offspring, np.empty((0, 8)), cfg))
    # 0 (or 0 × novelty = 0) beats every negative value: both non-viable bodies come first.
    assert keys[:2] == [(0, 1), (1, 0)]
    assert (1, 2) not in keys  # the failed lifetime still ranks last


def test_failed_lifetimes_rank_below_nonviable_bodies():
    parents = [_cand(0, 0, F, None, 0.1), _cand(0, 1, N, 0.0, 0.4)]
    offspring = [_cand(1, 0, F, None, 0.8)]
    for rule in ("last", "zero"):
        cfg = SurvivorSettings(mu=3, novelty=True, nonviable=rule)
        out = close_generation(parents, offspring, np.empty((0, 8)), cfg)
        assert _keys(out) == [(0, 1), (0, 0), (1, 0)]  # failed ones by key, after
        assert {s.key: s.combined for s in out.scores}[Key(0, 0)] is None


def test_ties_are_broken_by_the_lower_key_whatever_the_input_order():
    cands = [_cand(g, s, V, 1.0, 0.1 * (3 * g + s)) for g in (0, 1) for s in range(3)]
    cfg = SurvivorSettings(mu=4, novelty=False)
    out = close_generation(cands[:3][::-1], cands[3:][::-1], np.empty((0, 8)), cfg)
    assert _keys(out) == [(0, 0), (0, 1), (0, 2), (1, 0)]


def test_a_clone_of_an_archived_body_scores_novelty_zero():
    clone = _cand(1, 0, V, 0.2, 0.0)
    clone = Candidate(clone.key, V, 0.2, (0.3, 0.1, 0.0, 0.0, 0.5, 0.0, 0.0, 0.2))
    others = np.array([[0.3, 0.1, 0.0, 0.0, 0.5, 0.0, 0.0, 0.2], [1.0] * 8])
    parent = _cand(0, 0, V, 0.1, 0.9)
    out = close_generation([parent], [clone], others, SurvivorSettings(mu=2, novelty=True))
    scores = {s.key: s for s in out.scores}
    assert scores[clone.key].novelty == 0.0 and scores[clone.key].combined == 0.0
    assert scores[parent.key].novelty > 0


def test_novelty_is_computed_against_the_whole_archive_for_parents_too():
    rng = np.random.default_rng(3)
    others = rng.random((7, 8))
    parents = [Candidate(Key(0, i), V, 0.1 * i, tuple(rng.random(8))) for i in range(3)]
    offspring = [Candidate(Key(1, i), V, -0.1 * i, tuple(rng.random(8))) for i in range(3)]
    out = close_generation(parents, offspring, others, SurvivorSettings(mu=3, novelty=True))
    archive = np.vstack([others, [c.descriptors for c in parents + offspring]])
    expected = novelty_scores(archive, list(range(7, 13)), 1)
    assert [s.novelty for s in out.scores] == pytest.approx(expected, rel=0, abs=0)
    for s, c in zip(out.scores, parents + offspring, strict=True):
        assert s.combined == c.fitness * s.novelty
    without = close_generation(parents, offspring, others, SurvivorSettings(mu=3, novelty=False))
    assert all(s.combined is None for s in without.scores)  # no combined where unused


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(st.sampled_from([V, N, F]), st.floats(-2, 2, allow_nan=False), st.floats(0, 1)),
        min_size=1,
        max_size=12,
    ),
    st.booleans(),
    st.integers(1, 12),
)
def test_survivors_follow_the_specs_order(rows, novelty, mu):
    cands = [
        _cand(0, i, s, None if s is F else (0.0 if s is N else f), d)
        for i, (s, f, d) in enumerate(rows)
    ]
    out = close_generation(cands, [], np.empty((0, 8)), SurvivorSettings(mu=mu, novelty=novelty))
    score = {s.key: s for s in out.scores}

    def order(c: Candidate):
        value = score[c.key].combined if novelty else c.fitness
        return (int(c.standing), -(value if value is not None else -math.inf), c.key)

    assert [s.key for s in out.survivors] == [c.key for c in sorted(cands, key=order)][:mu]


def test_tournaments_use_the_same_order():
    # Three contestants, tournament size 3: every tournament sees all and must pick the viable
    # one with negative fitness over the non-viable body (and the literal rule the reverse).
    bodies = {Key(0, i): example("gecko") for i in range(3)}
    for rule, winner in (("last", Key(0, 2)), ("zero", Key(0, 0))):
        cfg = SurvivorSettings(mu=3, novelty=False, nonviable=rule)
        pop = [
            contestant(Key(0, 0), N, 0.0, None, cfg),
            contestant(Key(0, 1), F, None, None, cfg),
            contestant(Key(0, 2), V, -0.4, None, cfg),
        ]
        plans = make_offspring(1, pop, bodies, 7, 2, 0, 3)
        assert {p.parents[0].parent for p in plans} == {winner}


def test_an_unknown_rule_is_refused():
    with pytest.raises(ValueError, match="nonviable"):
        SurvivorSettings(mu=2, novelty=False, nonviable="first")  # type: ignore[arg-type]
