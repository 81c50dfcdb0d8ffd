"""Tournaments and (mu + lambda) survivor selection (SPEC §7)."""

import copy
import math
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.evolve.selection import (
    Contestant,
    Key,
    rank_key,
    select_survivors,
    tournament,
    tournaments,
)


def _pop(fitness):
    return [Contestant(Key(0, i), float(f)) for i, f in enumerate(fitness)]


def test_the_best_of_the_drawn_contestants_wins():
    pop = _pop([5.0, 1.0, 3.0, 4.0, 2.0])
    rng = np.random.default_rng(0)
    for _ in range(50):
        idx = copy.deepcopy(rng).choice(5, size=3, replace=False)  # what the tournament draws
        winner = tournament(pop, 3, rng)
        assert winner.fitness == max(pop[int(i)].fitness for i in idx)


def test_the_worst_can_never_win_a_tournament_of_distinct_contestants():
    pop = _pop([0.5, 0.1, 0.9, 0.3, 0.7, -2.0])
    wins = Counter(w.key.slot for w in tournaments(pop, 2000, 3, np.random.default_rng(1)))
    assert wins[5] == 0  # always beaten by the two others in its tournament
    assert wins[1] == 0  # second worst: would need the two others to be worse, only one is
    assert wins[2] > wins[4] > wins[0] > wins[3] > 0  # more wins for fitter individuals


def test_one_individual_can_win_several_tournaments():
    pop = _pop([10.0, 1.0, 2.0, 3.0])
    winners = tournaments(pop, 20, 3, np.random.default_rng(2))
    assert sum(w.key.slot == 0 for w in winners) > 1


def test_tournament_ties_go_to_the_lower_key():
    pop = [Contestant(Key(1, 2), 1.0), Contestant(Key(0, 7), 1.0), Contestant(Key(1, 0), 1.0)]
    assert tournament(pop, 3, np.random.default_rng(3)).key == Key(0, 7)


def test_tournament_size_must_fit():
    with pytest.raises(ValueError):
        tournament(_pop([1.0, 2.0]), 3, np.random.default_rng(0))


def test_survivors_are_the_best_by_fitness_then_lower_key():
    cands = [
        Contestant(Key(1, 0), 2.0),
        Contestant(Key(0, 3), 2.0),
        Contestant(Key(0, 1), 5.0),
        Contestant(Key(1, 1), -math.inf),
        Contestant(Key(0, 0), 0.0),
        Contestant(Key(0, 2), 2.0),
    ]
    best = select_survivors(cands, 4)
    assert [c.key for c in best] == [Key(0, 1), Key(0, 2), Key(0, 3), Key(1, 0)]


def test_failed_individuals_rank_below_non_viable_and_negative_ones():
    cands = [
        Contestant(Key(0, 0), -math.inf),
        Contestant(Key(0, 1), -1.0),
        Contestant(Key(0, 2), 0.0),
    ]
    assert [c.key.slot for c in select_survivors(cands, 3)] == [2, 1, 0]


def test_duplicate_candidates_are_refused():
    with pytest.raises(ValueError):
        select_survivors([Contestant(Key(0, 0), 1.0), Contestant(Key(0, 0), 2.0)], 1)


def test_nan_fitness_is_refused():
    with pytest.raises(ValueError):
        Contestant(Key(0, 0), math.nan)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.sampled_from([-1.0, 0.0, 0.5, 1.0, 2.0]), min_size=1, max_size=30),
    st.integers(1, 30),
)
def test_survivor_selection_matches_a_sort(fitness, mu):
    cands = [Contestant(Key(i % 3, i), f) for i, f in enumerate(fitness)]
    best = select_survivors(list(reversed(cands)), mu)
    assert len(best) == min(mu, len(cands))
    assert best == sorted(cands, key=lambda c: (-c.fitness, c.key.generation, c.key.slot))[:mu]
    # Nobody left out is better than a survivor.
    kept = {c.key for c in best}
    worst = max(rank_key(c) for c in best)
    assert all(rank_key(c) > worst for c in cands if c.key not in kept)
