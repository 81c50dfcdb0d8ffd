"""Raw MuJoCo rates for the speed benchmarks: the physics floor an episode is measured against.

Kept in :mod:`lamarckctl.sim`, the only package that imports mujoco; :mod:`lamarckctl.bench`
combines these rates with the engine's and the learner's into its numbers.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from mujoco.batch import Batch

from lamarckctl.sim.episode import STATE_SPEC, EpisodeRunner

if TYPE_CHECKING:
    from lamarckctl.body.tree import Body
    from lamarckctl.config import EpisodeSettings

__all__ = ["raw_step_rates", "engine_and_replay_rates"]


def raw_step_rates(runner: EpisodeRunner, n_steps: int, repeats: int) -> tuple[float, float]:
    """Raw ``mj_step`` steps/s of ``runner``'s model from its settled state with ctrl = 0.

    Returns:
        (1 core: one ``MjData``, 2 cores: a ``mujoco.batch.Batch`` of 2 simulations on 2
        threads), each the best of ``repeats``.
    """
    m = runner.compiled.model
    d = mujoco.MjData(m)
    batch = Batch(m, 2, nthread=2)
    one = two = 0.0
    for _ in range(repeats):
        mujoco.mj_setState(m, d, runner.settled_state, STATE_SPEC)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, n_steps)
        one = max(one, n_steps / (time.perf_counter() - t0))
        batch.state[:] = runner.settled_state
        t0 = time.perf_counter()
        batch.step(nstep=n_steps)
        two = max(two, 2 * n_steps / (time.perf_counter() - t0))
    return one, two


def engine_and_replay_rates(
    body: Body, settings: EpisodeSettings, params: np.ndarray, repeats: int
) -> tuple[float, float]:
    """Steps/s on one core: the engine on ``params``, and mj_step replaying its controls.

    The two alternate ``repeats`` times and the best rate of each counts, so that a burst of
    load from other processes on the machine hits neither more than the other.
    """
    runner = EpisodeRunner(body, settings, n_threads=1)
    cb = runner.compiled
    d = mujoco.MjData(cb.model)
    steps = params.shape[0] * settings.active_steps
    blocks = [
        min(settings.control_every, settings.active_steps - b * settings.control_every)
        for b in range(settings.n_updates)
    ]
    engine = replay = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        controls = runner.evaluate(params, record_controls=True).controls
        engine = max(engine, steps / (time.perf_counter() - t0))
        assert controls is not None
        t0 = time.perf_counter()
        for u in controls:
            mujoco.mj_setState(cb.model, d, runner.settled_state, STATE_SPEC)
            for b, nstep in enumerate(blocks):
                d.ctrl[cb.actuator_ids] = u[b]
                mujoco.mj_step(cb.model, d, nstep)
        replay = max(replay, steps / (time.perf_counter() - t0))
    return engine, replay
