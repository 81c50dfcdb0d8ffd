"""The warp engine on Warp's CPU device: agreement with the C engine, onsets, bits, failures.

Skipped without the ``gpu`` extra. Every runner here simulates ``PROBE_WORLDS`` worlds, the
fingerprint probe's, on its body (the snake): Warp compiles its kernels per model size (about a
minute the first time on the CPU device, seconds from its cache), so the tests share one set.

Tolerances (docs/gpu.md, "What differs"): the two engines start the active phase from the same
settled bits and differ only by MuJoCo Warp's float32 arithmetic. Measured on the example
bodies over 300 steps, a trajectory that stays regular drifts by 1e-8 to 3e-5 m in displacement;
a candidate whose contacts make the motion chaotic can drift by centimetres (a sliding or
tipping decision taken a step apart). So the tests compare displacement within
:data:`DRIFT_M` for gentle controllers, and require identical onsets wherever the trajectories
agree (displacements within :data:`AGREE_M`).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip(
    "mujoco_warp", reason="the gpu extra is not installed (pip install 'lamarckctl[gpu]')"
)

from lamarckctl.body.examples import example  # noqa: E402
from lamarckctl.config import EpisodeSettings  # noqa: E402
from lamarckctl.errors import SimulationError  # noqa: E402
from lamarckctl.sim import EpisodeRunner  # noqa: E402
from lamarckctl.sim.warp_engine import (  # noqa: E402
    PROBE_WORLDS,
    WarpEpisodeRunner,
    buffer_sizes,
)

SHORT = EpisodeSettings(settle_steps=50, active_steps=300, physics="warp")
BRIEF = EpisodeSettings(settle_steps=50, active_steps=100, physics="warp")
#: Displacement drift allowed between the engines for gentle controllers (metres, 300 steps).
DRIFT_M = 1e-4
#: Displacements this close: the trajectories agree, so their onsets must be equal.
AGREE_M = 1e-5


def _params(n: int, k: int, scale: float, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(0.0, scale, size=(k, n))


@pytest.fixture(scope="module")
def snake() -> tuple[WarpEpisodeRunner, EpisodeRunner]:
    body = example("snake")  # drags its hinges along the floor: onsets to count
    return WarpEpisodeRunner(body, SHORT, n_worlds=PROBE_WORLDS), EpisodeRunner(body, SHORT)


def test_warp_agrees_with_the_c_engine_within_float32_drift(snake) -> None:
    warp, c = snake
    params = _params(warp.n_params, PROBE_WORLDS, 0.3, seed=1)
    bw, bc = warp.evaluate(params), c.evaluate(params)
    assert np.array_equal(warp.settled_state, c.settled_state)  # the same start, bit for bit
    assert bc.contacts.sum() > 0
    drift = np.abs(bw.displacement - bc.displacement)
    assert drift.max() < DRIFT_M, drift
    agree = drift < AGREE_M
    assert agree.any()
    assert np.array_equal(bw.contacts[agree], bc.contacts[agree])
    # SPEC §4.7 from the warp engine's own measurements.
    expect = bw.displacement - bw.height_penalty - 0.005 * bw.contacts
    np.testing.assert_array_equal(bw.fitness, np.where(bw.contacts > 200, -1.0, expect))


def test_same_inputs_give_the_same_bits_and_padding_changes_nothing(snake) -> None:
    # A shorter episode (the same compiled kernels): bits, not drift, are tested here.
    warp = WarpEpisodeRunner(snake[0].body, BRIEF, n_worlds=PROBE_WORLDS)
    params = _params(warp.n_params, PROBE_WORLDS, 1.0, seed=2)
    one = warp.evaluate(params)
    # One candidate on the 4-world lane (the spare worlds copy it): the same bits as in a batch.
    alone = warp.evaluate(params[2])
    assert alone.fitness[0] == one.fitness[2] and alone.contacts[0] == one.contacts[2]
    # More candidates than worlds run in chunks, each the same as on its own; the first chunk
    # is the batch again: the same bits.
    six = warp.evaluate(np.concatenate([params, params[:2]]))
    assert np.array_equal(six.fitness[:4], one.fitness, equal_nan=True)
    assert np.array_equal(six.contacts[:4], one.contacts)
    assert six.fitness[5] == one.fitness[1]


def test_recorded_controls_are_those_of_the_c_engine_at_the_start(snake) -> None:
    warp, c = snake
    params = _params(warp.n_params, PROBE_WORLDS, 0.3, seed=3)
    uw = warp.evaluate(params, record_controls=True).controls
    uc = c.evaluate(params, record_controls=True).controls
    assert uw is not None and uc is not None and uw.shape == uc.shape
    # The first update reads the settled state itself (float32 on the device): equal to 1e-6.
    np.testing.assert_allclose(uw[:, 0], uc[:, 0], atol=1e-6)


def test_an_overflow_is_an_error_naming_the_body(snake) -> None:
    warp, _ = snake
    from lamarckctl.sim.warp_engine import BUFFER_OVERFLOWS

    with pytest.raises(SimulationError, match=warp.body.hash[:12]) as info:
        warp._overflowed(np.array([0, BUFFER_OVERFLOWS & 1, 0, 0]))
    assert "NEFC" in str(info.value) and "report this body" in str(info.value)


def test_buffers_grow_with_the_body() -> None:
    assert buffer_sizes(5) == (64, 256)
    assert buffer_sizes(37) == (512, 2048)
    ncon, nj = buffer_sizes(19)
    assert ncon >= 19 * 12 and nj == 4 * ncon


def test_the_warp_fingerprint_is_its_own_arithmetic() -> None:
    from lamarckctl.arithmetic import current

    c, w = current("mujoco"), current("warp")
    assert c.key != w.key
    assert "physics" not in c.payload  # the C engine's key is what it always was
    assert w.payload["physics"]["precision"] == "float32"
    assert w.payload["physics"]["device"] == "cpu"
    assert "warp engine" in w.summary
