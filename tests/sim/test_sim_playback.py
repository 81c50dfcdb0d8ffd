"""Replaying episodes (lamarckctl.sim.playback), checked against the reference episode."""

from __future__ import annotations

import numpy as np
import pytest

from lamarckctl.body import example
from lamarckctl.brain.layout import n_params
from lamarckctl.config import EpisodeSettings
from lamarckctl.sim.model import build_model
from lamarckctl.sim.playback import frame_every, play
from lamarckctl.sim.reference import reference_episode

SHORT = EpisodeSettings(settle_steps=60, active_steps=250, control_every=50)


def test_replay_ends_where_the_reference_episode_ends():
    body = example("spider")
    compiled = build_model(body)
    params = np.random.default_rng(4).normal(0, 0.5, n_params(body.n_hinges))
    ref = reference_episode(body, params, SHORT, compiled=compiled)
    frames = [f for f, _ in play(compiled, params, SHORT, every=100)]
    assert [f.step for f in frames] == [0, 100, 200, 250]
    assert frames[-1].displacement_m == ref.displacement[0]  # bit for bit: the same episode
    assert frames[0].displacement_m == 0.0


def test_replay_without_a_controller_holds_still():
    compiled = build_model(example("gecko"))
    frames = [f for f, _ in play(compiled, None, SHORT, every=250)]
    assert abs(frames[-1].displacement_m) < 1e-3


def test_frame_spacing():
    assert frame_every(20) == 25 and frame_every(1000) == 1
    with pytest.raises(ValueError, match="fps"):
        frame_every(0)
