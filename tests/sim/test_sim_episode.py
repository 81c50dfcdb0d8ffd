"""Episodes: settle reuse, batching, threads, determinism, fitness and contact onsets."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from lamarckctl.body.examples import example
from lamarckctl.body.modules import Face, ModuleType
from lamarckctl.body.tree import Body, Node
from lamarckctl.config import EpisodeSettings
from lamarckctl.errors import ConfigError
from lamarckctl.sim import EpisodeRunner, fitness, height_penalty
from lamarckctl.sim.episode import STATE_SPEC, count_onsets
from lamarckctl.sim.reference import reference_episode

F, T = Face, ModuleType
SHORT = EpisodeSettings(settle_steps=50, active_steps=300)

#: Four legs straight down (brick, then a hinge off its BOTTOM face): the hinges are the lowest
#: point, so a drop with no settle phase lands all four on the floor, once each.
_LEG = Node(T.BRICK, 0, ((F.BOTTOM, Node(T.HINGE, 0)),))
TABLE = Body(Node(T.CORE, 0, tuple((f, _LEG) for f in (F.FRONT, F.BACK, F.LEFT, F.RIGHT))))


def _params(runner: EpisodeRunner, k: int, scale: float = 1.0, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).normal(0.0, scale, size=(k, runner.n_params))


@pytest.fixture(scope="module")
def snake() -> EpisodeRunner:
    # The snake drags its hinges along the floor: many contact onsets to count.
    return EpisodeRunner(example("snake"), SHORT)


def test_engine_equals_the_step_by_step_reference(snake: EpisodeRunner) -> None:
    """The settle phase reused from memory gives what simulating it again gives, bit for bit."""
    params = _params(snake, 3, seed=1)
    batch = snake.evaluate(params)
    assert batch.contacts.sum() > 0
    for i in range(3):
        ref = reference_episode(snake.body, params[i], SHORT, contacts="sensor")
        assert ref.fitness[0] == batch.fitness[i]
        assert ref.displacement[0] == batch.displacement[i]
        assert ref.contacts[0] == batch.contacts[i]


def test_sensor_onsets_equal_a_scan_of_the_contact_list(snake: EpisodeRunner) -> None:
    params = _params(snake, 2, seed=2)
    batch = snake.evaluate(params)
    for i in range(2):
        scan = reference_episode(snake.body, params[i], SHORT, contacts="scan")
        assert scan.contacts[0] == batch.contacts[i]


def test_settled_state_is_simulated_once_and_restored_exactly(snake: EpisodeRunner) -> None:
    m = snake.compiled.model
    d = mujoco.MjData(m)
    for _ in range(SHORT.settle_steps):
        mujoco.mj_step(m, d)
    state = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
    mujoco.mj_getState(m, d, state, STATE_SPEC)
    assert np.array_equal(state, snake.settled_state)
    params = _params(snake, 2, seed=3)
    first = snake.evaluate(params)
    second = snake.evaluate(params)  # runs after another episode: the state must be restored
    assert np.array_equal(first.fitness, second.fitness)
    assert np.array_equal(snake.settled_state, state)


def test_batched_equals_one_by_one(snake: EpisodeRunner) -> None:
    params = _params(snake, 5, seed=4)
    batch = snake.evaluate(params)
    for i in range(5):
        alone = snake.evaluate(params[i])
        assert alone.fitness[0] == batch.fitness[i]
        assert alone.contacts[0] == batch.contacts[i]


def test_one_and_two_threads_agree(snake: EpisodeRunner) -> None:
    params = _params(snake, 4, seed=5)
    two = EpisodeRunner(snake.body, SHORT, n_threads=2).evaluate(params)
    one = snake.evaluate(params)
    assert np.array_equal(one.fitness, two.fitness)
    assert np.array_equal(one.contacts, two.contacts)


def test_a_new_runner_is_deterministic(snake: EpisodeRunner) -> None:
    params = _params(snake, 3, seed=6)
    again = EpisodeRunner(example("snake"), SHORT).evaluate(params)
    assert np.array_equal(again.fitness, snake.evaluate(params).fitness)


def test_zero_parameters_hold_the_robot_still() -> None:
    runner = EpisodeRunner(example("gecko"), SHORT)
    batch = runner.evaluate(np.zeros((1, runner.n_params)))
    assert abs(batch.displacement[0]) < 1e-6
    assert batch.contacts[0] == 0
    assert batch.fitness[0] == batch.displacement[0]  # flat body: no height penalty


def test_random_controllers_move_the_robot(snake: EpisodeRunner) -> None:
    batch = snake.evaluate(_params(snake, 3, seed=7))
    assert np.all(np.abs(batch.displacement) > 1e-5) and np.abs(batch.displacement).max() > 5e-3
    assert len(set(batch.fitness.tolist())) == 3


def test_dropped_hinges_touch_down_once_each() -> None:
    drop = EpisodeSettings(settle_steps=0, active_steps=300)
    runner = EpisodeRunner(TABLE, drop)
    batch = runner.evaluate(np.zeros((1, runner.n_params)))
    assert batch.contacts[0] == 4


def test_hinges_resting_after_settling_are_not_onsets() -> None:
    rest = EpisodeSettings(settle_steps=300, active_steps=300)
    runner = EpisodeRunner(TABLE, rest)
    batch = runner.evaluate(np.zeros((1, runner.n_params)))
    assert batch.contacts[0] == 0


def test_contact_limit_gives_minus_one() -> None:
    strict = EpisodeSettings(settle_steps=0, active_steps=300, contact_limit=3)
    runner = EpisodeRunner(TABLE, strict)
    batch = runner.evaluate(np.zeros((1, runner.n_params)))
    assert batch.contacts[0] == 4 and batch.fitness[0] == -1.0


def test_height_penalty_is_zero_for_a_flat_body_and_positive_when_propped_up() -> None:
    assert EpisodeRunner(example("gecko"), SHORT).height_penalty == 0.0
    # The table stands on 0.10 m legs below the core's bottom: it pays those 0.10 m.
    table = EpisodeRunner(TABLE, SHORT)
    assert table.height_penalty == pytest.approx(0.10, abs=1e-12)
    batch = table.evaluate(np.zeros((2, table.n_params)))
    np.testing.assert_allclose(batch.fitness, batch.displacement - 0.10 - 0.005 * batch.contacts)
    assert height_penalty(0.11, 0.01) == 0.0 and height_penalty(0.2, 0.01) == pytest.approx(0.09)


def test_fitness_formula_cases() -> None:
    s = EpisodeSettings()
    d = np.array([1.0, 1.0, 1.0, 0.5, np.nan])
    c = np.array([0, 200, 201, 10, 0])
    f = fitness(d, c, 0.05, s)
    np.testing.assert_allclose(f[:4], [0.95, 1.0 - 0.05 - 1.0, -1.0, 0.5 - 0.05 - 0.05])
    assert np.isnan(f[4])


def test_count_onsets_on_a_hand_made_sequence() -> None:
    # one hinge, 6 steps: touch pattern 1 1 0 1 0 1 after a touching step → 2 onsets
    touch = np.array([[[1], [1], [0], [1], [0], [1]]], dtype=bool)
    assert count_onsets(touch, np.array([[True]]))[0] == 2
    assert count_onsets(touch, np.array([[False]]))[0] == 3


def test_control_updates_on_a_partial_last_block(snake: EpisodeRunner) -> None:
    odd = EpisodeSettings(settle_steps=50, active_steps=250, control_every=100)
    assert odd.n_updates == 3
    runner = EpisodeRunner(snake.body, odd)
    params = _params(runner, 2, seed=8)
    batch = runner.evaluate(params)
    for i in range(2):
        ref = reference_episode(snake.body, params[i], odd)
        assert ref.fitness[0] == batch.fitness[i]


def test_joint_velocity_inputs_variant_runs_and_matches_reference() -> None:
    s = EpisodeSettings(settle_steps=50, active_steps=200, joint_velocity_inputs=True)
    runner = EpisodeRunner(example("gecko"), s)
    assert runner.n_params == 1392 + 97 * 6
    params = _params(runner, 2, seed=9)
    batch = runner.evaluate(params)
    assert reference_episode(runner.body, params[1], s).fitness[0] == batch.fitness[1]


def test_unstable_candidates_get_nan_fitness(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # where MuJoCo would append its warnings to MUJOCO_LOG.TXT
    runner = EpisodeRunner(example("snake"), SHORT)
    # A servo this stiff at this time step makes MuJoCo report a bad acceleration. The batch
    # copies the model on the first evaluation, so the change only affects the active phase.
    runner.compiled.model.actuator_gainprm[:, 0] = 1e12
    runner.compiled.model.actuator_biasprm[:, 1] = -1e12
    batch = runner.evaluate(_params(runner, 2, scale=3.0, seed=10))
    assert batch.failed.all() and np.isnan(batch.displacement).all()
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_bad_arguments_are_rejected(snake: EpisodeRunner) -> None:
    with pytest.raises(ConfigError, match="expected"):
        snake.evaluate(np.zeros((2, snake.n_params + 1)))
    with pytest.raises(ConfigError, match="NaN"):
        snake.evaluate(np.full((1, snake.n_params), np.nan))
    with pytest.raises(ConfigError, match="no hinge"):
        EpisodeRunner(Body.core_only(), SHORT)
    with pytest.raises(ConfigError, match="n_threads"):
        EpisodeRunner(example("gecko"), SHORT, n_threads=0)
    assert len(snake.evaluate(np.zeros((0, snake.n_params)))) == 0


def test_runner_is_the_batch_fitness_callable(snake: EpisodeRunner) -> None:
    params = _params(snake, 2, seed=11)
    assert np.array_equal(snake(params), snake.evaluate(params).fitness)


def test_recorded_controls_replay_the_episode_open_loop(snake: EpisodeRunner) -> None:
    params = _params(snake, 2, seed=12)
    batch = snake.evaluate(params, record_controls=True)
    assert batch.controls is not None and batch.controls.shape == (2, SHORT.n_updates, 8)
    assert np.all(np.abs(batch.controls) <= np.pi / 2)
    m = snake.compiled.model
    for i in range(2):
        d = mujoco.MjData(m)
        mujoco.mj_setState(m, d, snake.settled_state, STATE_SPEC)
        x0 = d.qpos[0]
        for u in batch.controls[i]:
            d.ctrl[snake.compiled.actuator_ids] = u
            mujoco.mj_step(m, d, SHORT.control_every)
        assert d.qpos[0] - x0 == batch.displacement[i]
    assert snake.evaluate(params).controls is None


def test_touch_flags_fast_path_equals_the_general_one() -> None:
    from lamarckctl.sim.episode import touch_flags

    adr = np.arange(8).reshape(4, 2)
    data = np.random.default_rng(0).integers(0, 3, size=(3, 5, 8)).astype(float)
    fast = touch_flags(data, adr, paired=True)
    assert np.array_equal(fast, touch_flags(data, adr, paired=False))
    assert np.array_equal(fast, touch_flags(data, adr))
    assert np.array_equal(fast[..., 1], (data[..., 2] > 0) | (data[..., 3] > 0))
