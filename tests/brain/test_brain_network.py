"""The batched forward pass: one network per row, bit-identical alone or in a batch."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lamarckctl.brain import Brain, BrainLayout, forward, layout_for
from lamarckctl.errors import ConfigError


def _plain(layout: BrainLayout, p: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The network written out for one vector with matrix products."""
    layers = layout.unpack(p)
    for i, (w, b) in enumerate(layers):
        x = np.tanh(x @ w[0] + b[0])
        if i == len(layers) - 1:
            x = x * (math.pi / 2)
    return x


@pytest.mark.parametrize(("h", "velocities"), [(1, False), (4, False), (12, False), (6, True)])
def test_batched_equals_row_by_row_bit_for_bit(h: int, velocities: bool) -> None:
    layout = BrainLayout(h, velocities)
    rng = np.random.default_rng(h)
    params = rng.normal(0.0, 0.5, size=(7, layout.n_params))
    inputs = rng.normal(0.0, 1.0, size=(7, layout.n_inputs))
    batched = forward(params, inputs, layout)
    assert batched.shape == (7, h)
    for i in range(7):
        alone = forward(params[i : i + 1], inputs[i : i + 1], layout)
        assert np.array_equal(alone[0], batched[i])


def test_forward_matches_the_written_out_network() -> None:
    layout = BrainLayout(4)
    rng = np.random.default_rng(3)
    params = rng.normal(0.0, 0.3, size=(3, layout.n_params))
    inputs = rng.normal(0.0, 1.0, size=(3, layout.n_inputs))
    out = Brain(layout, params)(inputs)
    for i in range(3):
        np.testing.assert_allclose(out[i], _plain(layout, params[i], inputs[i]), atol=1e-12)


def test_outputs_are_targets_within_the_servo_range() -> None:
    layout = BrainLayout(5)
    rng = np.random.default_rng(0)
    params = rng.normal(0.0, 50.0, size=(4, layout.n_params))
    out = forward(params, rng.normal(0.0, 10.0, size=(4, layout.n_inputs)), layout)
    assert np.all(np.abs(out) <= math.pi / 2)
    assert np.abs(out).max() > 1.5  # large weights saturate near the limit


def test_zero_parameters_give_zero_targets() -> None:
    layout = BrainLayout(6)
    x = np.random.default_rng(1).normal(size=(2, layout.n_inputs))
    assert np.array_equal(forward(np.zeros((2, layout.n_params)), x), np.zeros((2, 6)))


def test_each_row_uses_its_own_parameters() -> None:
    layout = BrainLayout(3)
    rng = np.random.default_rng(5)
    params = np.stack([rng.normal(size=layout.n_params), np.zeros(layout.n_params)])
    x = np.tile(rng.normal(size=layout.n_inputs), (2, 1))
    out = forward(params, x, layout)
    assert np.any(out[0] != 0) and np.all(out[1] == 0)


def test_output_column_and_bias_of_a_hinge_drive_only_that_output() -> None:
    layout = BrainLayout(4)
    rng = np.random.default_rng(2)
    p = rng.normal(0.0, 0.3, size=layout.n_params)
    x = rng.normal(size=(1, layout.n_inputs))
    q = p.copy()
    out_col = np.setdiff1d(layout.hinge_param_indices(2), np.arange(layout.weight_slices[1].start))
    q[out_col] += 1.0
    a, b = forward(p[None], x, layout)[0], forward(q[None], x, layout)[0]
    assert a[2] != b[2]
    assert np.array_equal(np.delete(a, 2), np.delete(b, 2))


def test_layout_is_inferred_from_shapes() -> None:
    assert layout_for(2172, 21) == BrainLayout(12)
    assert layout_for(1392 + 97 * 4, 17) == BrainLayout(4, True)
    with pytest.raises(ConfigError, match="no controller"):
        layout_for(2000, 21)


def test_forward_rejects_mismatched_batches() -> None:
    layout = BrainLayout(4)
    with pytest.raises(ConfigError, match="parameter vectors"):
        forward(np.zeros((2, layout.n_params)), np.zeros((3, 13)), layout)
    with pytest.raises(ConfigError, match="inputs have shape"):
        Brain(layout, np.zeros((2, layout.n_params)))(np.zeros((2, 12)))
