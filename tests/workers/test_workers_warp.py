"""A warp lifetime on a process-pool worker: the bits of the same lifetime run here.

Skipped without the ``gpu`` extra. A resumed run recomputes lifetimes in a new process; this
is what makes it exact for the warp engine (tests/driver/test_driver_warp.py kills and resumes
a whole run, marked slow: Warp compiles kernels for each new body size it meets).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip(
    "mujoco_warp", reason="the gpu extra is not installed (pip install 'lamarckctl[gpu]')"
)

from lamarckctl.arithmetic import current  # noqa: E402
from lamarckctl.body.examples import example  # noqa: E402
from lamarckctl.config import EpisodeSettings, LearningSettings  # noqa: E402
from lamarckctl.evolve.selection import Key  # noqa: E402
from lamarckctl.workers.lifetime import run_lifetime  # noqa: E402
from lamarckctl.workers.process import ProcessWorkers  # noqa: E402
from lamarckctl.workers.tasks import LifetimeTask  # noqa: E402

# The snake with 4 candidates: the warp tests' body and worlds (one set of compiled kernels).
LEARNING = LearningSettings(budget=4, popsize=4)
EPISODE = EpisodeSettings(settle_steps=50, active_steps=100, physics="warp")


def test_a_warp_lifetime_in_a_worker_process_has_the_bits_of_one_run_here() -> None:
    fp = current("warp")
    task = LifetimeTask(
        1, Key(0, 0), example("snake").to_json(), None, LEARNING, EPISODE, 3, arithmetic=fp.key
    )
    here = run_lifetime(task)
    assert here.status == "ok" and here.fingerprint == fp.key
    with ProcessWorkers(1) as pool:
        there = pool.submit(task).result()
    assert there.status == "ok", there.reason
    assert there.fingerprint == here.fingerprint
    assert there.fitness == here.fitness and there.initial_fitness == here.initial_fitness
    assert np.array_equal(there.best_params, here.best_params)
    assert np.array_equal(there.curve_best, here.curve_best)
    assert there.contacts == here.contacts


def test_a_c_engine_worker_refuses_a_warp_run() -> None:
    """A task of a warp run names the warp fingerprint: the C engine's key never passes."""
    task = LifetimeTask(
        1,
        Key(0, 0),
        example("snake").to_json(),
        None,
        LEARNING,
        EPISODE.model_copy(update={"physics": "mujoco"}),
        3,
        arithmetic=current("warp").key,
    )
    res = run_lifetime(task)
    assert res.status == "refused" and res.reason is not None
    assert current("warp").key in res.reason and res.fingerprint == current().key
