"""The controller's parameter layout: counts, slices and the hinge/shared index split."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamarckctl.brain import BrainLayout, n_params
from lamarckctl.errors import ConfigError


@pytest.mark.parametrize(("h", "expected"), [(1, 1457), (4, 1652), (6, 1782), (12, 2172)])
def test_parameter_count_follows_the_architecture(h: int, expected: int) -> None:
    assert BrainLayout(h).n_params == expected == 1392 + 65 * h
    assert n_params(h) == expected


@pytest.mark.parametrize("h", [1, 4, 12])
def test_joint_velocity_variant_has_2h_plus_9_inputs(h: int) -> None:
    layout = BrainLayout(h, joint_velocity_inputs=True)
    assert layout.n_inputs == 2 * h + 9
    assert layout.sizes == (2 * h + 9, 32, 16, 32, h)
    assert layout.n_params == 1392 + 97 * h


def test_slices_tile_the_vector_in_order_weight_then_bias() -> None:
    layout = BrainLayout(5)
    edges = []
    for w, b in zip(layout.weight_slices, layout.bias_slices, strict=True):
        edges += [(w.start, w.stop), (b.start, b.stop)]
    assert edges[0][0] == 0 and edges[-1][1] == layout.n_params
    for (_, stop), (start, _) in zip(edges[:-1], edges[1:], strict=True):
        assert stop == start
    assert [s.stop - s.start for s in layout.bias_slices] == [32, 16, 32, 5]


@settings(max_examples=30, deadline=None)
@given(h=st.integers(1, 12), velocities=st.booleans())
def test_hinge_and_shared_indices_partition_the_vector(h: int, velocities: bool) -> None:
    layout = BrainLayout(h, velocities)
    parts = [layout.shared_param_indices()] + [layout.hinge_param_indices(j) for j in range(h)]
    joined = np.concatenate(parts)
    assert joined.size == layout.n_params
    assert np.array_equal(np.sort(joined), np.arange(layout.n_params))
    per_hinge = 32 * (2 if velocities else 1) + 32 + 1
    assert all(p.size == per_hinge for p in parts[1:])


@pytest.mark.parametrize("velocities", [False, True])
def test_hinge_indices_are_its_input_rows_output_column_and_bias(velocities: bool) -> None:
    h = 4
    layout = BrainLayout(h, velocities)
    p = np.arange(layout.n_params, dtype=float)
    (w0, _), _, _, (w3, b3) = layout.unpack(p)
    for j in range(h):
        rows = [9 + j] + ([9 + h + j] if velocities else [])
        expected = np.concatenate([w0[0, rows].ravel(), w3[0, :, j], b3[0, [j]]])
        assert np.array_equal(np.sort(expected).astype(np.int64), layout.hinge_param_indices(j))


def test_shared_indices_are_body_rows_and_hidden_layers() -> None:
    layout = BrainLayout(3)
    p = np.arange(layout.n_params, dtype=float)
    (w0, b0), (w1, b1), (w2, b2), _ = layout.unpack(p)
    expected = np.concatenate(
        [w0[0, :9].ravel(), b0[0], w1[0].ravel(), b1[0], w2[0].ravel(), b2[0]]
    )
    assert np.array_equal(expected.astype(np.int64), layout.shared_param_indices())


def test_row_major_weights_keep_an_input_row_contiguous() -> None:
    layout = BrainLayout(2)
    idx = layout.hinge_param_indices(1)
    start = layout.weight_slices[0].start + (9 + 1) * 32
    assert np.array_equal(idx[:32], np.arange(start, start + 32))


@pytest.mark.parametrize("bad", [0, -1, True, 2.5])
def test_layout_rejects_a_brain_without_hinges(bad: object) -> None:
    with pytest.raises(ConfigError, match="n_hinges"):
        BrainLayout(bad)  # type: ignore[arg-type]


def test_hinge_index_out_of_range() -> None:
    with pytest.raises(IndexError):
        BrainLayout(3).hinge_param_indices(3)


def test_unpack_rejects_wrong_length() -> None:
    with pytest.raises(ConfigError, match=r"expected \(k, 1652\)"):
        BrainLayout(4).unpack(np.zeros((2, 1651)))


def test_layout_for_a_body_counts_its_hinges() -> None:
    from lamarckctl.body.examples import example

    assert BrainLayout.for_body(example("gecko")).n_params == 1392 + 65 * 6
    assert BrainLayout.for_body(example("spider"), True).n_inputs == 9 + 2 * 8
