"""Novelty against the archive and combined fitness (SPEC §7.1)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lamarckctl.evolve.novelty import combined_fitness, novelty_scores


def _brute(archive, members, k):
    out = []
    for i in members:
        d = sorted(
            float(np.linalg.norm(archive[i] - archive[j])) for j in range(len(archive)) if j != i
        )
        out.append(float(np.mean(d[:k])) if d else 0.0)
    return np.array(out)


def test_a_clone_scores_zero_and_its_original_too():
    archive = np.array([[0.1] * 8, [0.5] * 8, [0.1] * 8])
    nov = novelty_scores(archive, [0, 1, 2])
    assert nov[0] == 0.0 and nov[2] == 0.0
    assert nov[1] == pytest.approx(np.linalg.norm(np.full(8, 0.4)))


def test_many_identical_entries_all_score_zero():
    archive = np.vstack([np.full((5, 8), 0.3), np.full((1, 8), 0.9)])
    assert np.all(novelty_scores(archive, range(5), k=2) == 0.0)
    assert novelty_scores(archive, [5])[0] == pytest.approx(np.linalg.norm(np.full(8, 0.6)))


def test_the_entry_itself_is_never_its_own_neighbour():
    archive = np.array([[0.0] * 8, [1.0] + [0.0] * 7])
    assert np.allclose(novelty_scores(archive, [0, 1]), [1.0, 1.0])


def test_alone_in_the_archive_scores_zero():
    assert novelty_scores(np.zeros((1, 8)), [0]).tolist() == [0.0]
    assert novelty_scores(np.zeros((3, 8)), []).shape == (0,)


def test_k_larger_than_the_archive_averages_what_there_is():
    archive = np.array([[0.0] * 8, [1.0] + [0.0] * 7, [3.0] + [0.0] * 7])
    assert novelty_scores(archive, [0], k=5)[0] == pytest.approx(2.0)


def test_bad_members_are_refused():
    with pytest.raises(ValueError):
        novelty_scores(np.zeros((3, 8)), [3])


@settings(max_examples=40, deadline=None)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(1, 25), st.just(8)),
        elements=st.sampled_from([0.0, 0.25, 0.5, 1.0]),
    ),
    st.integers(1, 4),
    st.data(),
)
def test_novelty_equals_brute_force(archive, k, data):
    members = data.draw(st.lists(st.integers(0, len(archive) - 1), max_size=10))
    assert np.allclose(novelty_scores(archive, members, k), _brute(archive, members, k), atol=1e-12)


def test_combined_fitness_is_the_product_even_when_negative():
    loc = np.array([2.0, -1.0, 0.0, -0.5])
    nov = np.array([0.5, 2.0, 3.0, 0.0])
    assert combined_fitness(loc, nov).tolist() == [1.0, -2.0, 0.0, -0.0]
    # The paper's formula: more novelty makes a negative fitness worse.
    assert (
        combined_fitness(np.array([-1.0]), np.array([0.9]))[0]
        < combined_fitness(np.array([-1.0]), np.array([0.1]))[0]
    )


def test_a_failed_individual_stays_minus_infinity():
    out = combined_fitness(np.array([-math.inf, -math.inf]), np.array([0.0, 1.0]))
    assert np.all(np.isneginf(out))
