"""Episodes of one body: settle once, then many controllers at a time (SPEC §4).

An :class:`EpisodeRunner` is built once per body. It compiles the model, simulates the settle
phase once with ctrl = 0 and keeps the full integration state (``mjSTATE_INTEGRATION``: time,
qpos, qvel, act, warm start, ctrl, applied forces, ...). Every episode starts from a bit-exact copy
of that state, so reusing it is indistinguishable from simulating the settle phase again.

:meth:`EpisodeRunner.evaluate` runs the active phase of k controllers together on a
``mujoco.batch.Batch`` (C threads over the k simulations): the active phase is cut into blocks of
``control_every`` steps. At the start of each block (active steps 0, 100, 200, ...: 150 updates
in 15000 steps) the controllers of all k candidates run once, as one batched numpy pass, on the
state reached so far, and ``ctrl ← clip(0.5·ctrl + 0.5·net(state), ±π/2)``; the block's steps then
run in C with ctrl held, recording the contact sensors after every step. Python does a constant
amount of work per block and none per step.

Hinge–floor contacts come from MuJoCo's own contact sensors (two per hinge: stator and rotor body
against the floor, ``data = found``). A hinge touches the floor on a step when either sensor is
non-zero; an *onset* is a step on which it touches and did not on the step before. The step before
the first active step is the last settle step, so a hinge resting on the floor after settling is
not an onset. Sensor values recorded after a step describe the contacts MuJoCo found during that
step.

A candidate whose simulation becomes unstable (MuJoCo raises a warning: NaN or huge
accelerations, full contact buffers) or whose state is not finite gets NaN displacement and NaN
fitness; the learning loop treats NaN as a failed candidate. Results are bit-identical whether a
candidate runs alone or in a batch, and whatever the thread count.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco.batch import Batch
from mujoco.batch import SimulationError as BatchError

from lamarckctl.body.tree import Body
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.brain.network import Brain
from lamarckctl.config import EpisodeSettings
from lamarckctl.errors import ConfigError, SimulationError
from lamarckctl.sim.fitness import fitness, height_penalty, settle_targets
from lamarckctl.sim.model import CTRL_LIMIT, CompiledBody, build_model
from lamarckctl.sim.observe import Observer

__all__ = [
    "EpisodeBatch",
    "EpisodeRunner",
    "STATE_SPEC",
    "checked_params",
    "touch_flags",
    "count_onsets",
]

#: The state components saved after settling and loaded into every simulation: all of them
#: that the integrator reads, which is also what a ``mujoco.batch.Batch`` row holds.
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True, eq=False)
class EpisodeBatch:
    """The outcome of k episodes of one body.

    Attributes:
        fitness: f (k,), SPEC §4.7; NaN for a failed simulation.
        displacement: d (k,), core displacement along +x over the active phase (metres); NaN
            for a failed simulation.
        contacts: c (k,), hinge–floor contact onsets during the active phase.
        height_penalty: l, the body's height penalty (metres), the same for every episode.
        controls: the ctrl vector applied in each control block (k, n_updates, h), in hinge BFS
            order, when asked for with ``record_controls``; else None. Replaying it open-loop
            from the settled state reproduces the episode.
    """

    fitness: np.ndarray
    displacement: np.ndarray
    contacts: np.ndarray
    height_penalty: float
    controls: np.ndarray | None = None

    @property
    def failed(self) -> np.ndarray:
        """(k,) bool: the candidates whose simulation became unstable."""
        return np.isnan(self.fitness)

    def __len__(self) -> int:
        return int(self.fitness.shape[0])


def touch_flags(
    sensordata: np.ndarray, sensor_adr: np.ndarray, paired: bool | None = None
) -> np.ndarray:
    """Per step and hinge, whether the hinge touches the floor.

    Args:
        sensordata: recorded sensor values (..., nsensordata).
        sensor_adr: (h, 2) addresses of each hinge's stator and rotor contact sensors.
        paired: whether the sensors are exactly ``[stator_0, rotor_0, stator_1, ...]`` (the
            model's layout); computed when None.

    Returns:
        (..., h) bool.
    """
    if paired is None:
        paired = is_paired(sensor_adr, sensordata.shape[-1])
    if paired:
        # Strided views: no copies, unlike fancy indexing.
        return (sensordata[..., 0::2] > 0) | (sensordata[..., 1::2] > 0)
    return (sensordata[..., sensor_adr[:, 0]] > 0) | (sensordata[..., sensor_adr[:, 1]] > 0)


def checked_params(params: np.ndarray, n_params: int, n_hinges: int) -> np.ndarray:
    """Controller parameters as a (k, P) float64 array (one vector (P,) becomes k = 1).

    Raises:
        ConfigError: another shape, or non-finite values.
    """
    p = np.asarray(params, dtype=np.float64)
    if p.ndim == 1:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != n_params:
        raise ConfigError(
            f"params have shape {np.shape(params)}, expected (k, {n_params}) "
            f"for a body with {n_hinges} hinges"
        )
    if not np.isfinite(p).all():
        raise ConfigError("params contain NaN or infinity; pass finite controller parameters")
    return p


def is_paired(sensor_adr: np.ndarray, nsensordata: int) -> bool:
    """Whether the contact sensors are all the sensor data, stator and rotor side by side."""
    h = sensor_adr.shape[0]
    return nsensordata == 2 * h and bool(np.array_equal(sensor_adr.ravel(), np.arange(2 * h)))


def count_onsets(touch: np.ndarray, before: np.ndarray) -> np.ndarray:
    """Contact onsets per simulation: steps that touch after a step that did not.

    Args:
        touch: (k, n, h) bool, touch flags of n consecutive steps.
        before: (k, h) bool, the flags of the step before the first.

    Returns:
        (k,) int64 number of onsets, summed over hinges.
    """
    first = touch[:, 0, :] & ~before
    later = touch[:, 1:, :] & ~touch[:, :-1, :]
    return first.sum(axis=1, dtype=np.int64) + later.sum(axis=(1, 2), dtype=np.int64)


def _keep_mujoco_log_off_disk() -> None:
    """Stop MuJoCo appending its warnings to ``MUJOCO_LOG.TXT`` in the working directory.

    An unstable candidate is data here (NaN fitness, counted by the learner); a run should not
    leave log files in the user's directory. Warnings still reach stderr.
    """
    cfg = mujoco.MjLogConfig.get()
    if cfg.logto_file:
        cfg.logto_file = False
        cfg.set()


class _Lane:
    """A batch of k simulations with its bound state views and record buffers."""

    def __init__(self, model: mujoco.MjModel, k: int, n_threads: int) -> None:
        self.batch = Batch(model, k, nthread=n_threads)
        self.state = self.batch.state
        self.qpos = self.batch.bind("qpos")
        self.qvel = self.batch.bind("qvel")
        self.ctrl = self.batch.bind("ctrl")
        self.warning = self.batch.warning
        self._buffers: dict[int, dict[str, np.ndarray]] = {}
        self._shape = (k, model.nsensordata)

    def buffer(self, nstep: int) -> dict[str, np.ndarray]:
        buf = self._buffers.get(nstep)
        if buf is None:
            k, ns = self._shape
            buf = {"sensordata": np.zeros((k, nstep, ns))}
            self._buffers[nstep] = buf
        return buf


class EpisodeRunner:
    """Runs episodes of one body: compile and settle once, then evaluate batches of controllers.

    Args:
        body: the body; it needs at least one hinge (non-viable bodies are the caller's to skip).
        settings: episode settings.
        n_threads: C threads over the simulations of a batch (1 runs on the calling thread).

    Raises:
        ConfigError: the body has no hinge, or ``n_threads`` < 1.
        SimulationError: the model does not compile, or the settle phase is unstable.
    """

    def __init__(
        self, body: Body, settings: EpisodeSettings | None = None, n_threads: int = 1
    ) -> None:
        self.settings = settings if settings is not None else EpisodeSettings()
        if body.n_hinges < 1:
            raise ConfigError(
                "the body has no hinge, so it has no controller to evaluate; skip non-viable bodies"
            )
        if not isinstance(n_threads, int) or n_threads < 1:
            raise ConfigError(f"n_threads must be an integer >= 1, got {n_threads!r}")
        self.body = body
        self.n_threads = n_threads
        _keep_mujoco_log_off_disk()
        self.compiled: CompiledBody = build_model(body, self.settings.clearance_m)
        self.layout = BrainLayout(body.n_hinges, self.settings.joint_velocity_inputs)
        self.height_penalty = height_penalty(
            self.compiled.spawn_height_m, self.settings.clearance_m, self.settings.height_penalty
        )
        self._observe = Observer(self.compiled, self.settings.joint_velocity_inputs)
        self._paired = is_paired(self.compiled.contact_sensor_adr, self.compiled.model.nsensordata)
        self._settled, self._touch0 = self._settle()
        self._lanes: dict[int, _Lane] = {}

    # -- settle ----------------------------------------------------------------------------------
    def _settle(self) -> tuple[np.ndarray, np.ndarray]:
        m = self.compiled.model
        d = mujoco.MjData(m)
        # ctrl 0, or the authors' fixed random targets; held through the settle phase and part
        # of the settled state, so the first control update blends from them.
        d.ctrl[self.compiled.actuator_ids] = settle_targets(
            self.compiled.n_hinges, self.settings.settle_target_sd
        )
        if self.settings.settle_steps:
            mujoco.mj_step(m, d, self.settings.settle_steps)
        state = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
        mujoco.mj_getState(m, d, state, STATE_SPEC)
        if d.warning.number.any() or not np.isfinite(state).all():
            raise SimulationError(
                f"body {self.body.hash[:12]} is unstable while settling; report this body"
            )
        # Touch flags of the last settle step (none when there is no settle phase).
        touch0 = touch_flags(d.sensordata, self.compiled.contact_sensor_adr)
        if not self.settings.settle_steps:
            touch0 = np.zeros(self.compiled.n_hinges, dtype=bool)
        return state, touch0

    @property
    def settled_state(self) -> np.ndarray:
        """A copy of the integration state after the settle phase (``STATE_SPEC``)."""
        return self._settled.copy()

    @property
    def n_params(self) -> int:
        """P, the length of a controller's parameter vector."""
        return self.layout.n_params

    # -- active phase ------------------------------------------------------------------------------
    def _lane(self, k: int) -> _Lane:
        lane = self._lanes.get(k)
        if lane is None:
            lane = _Lane(self.compiled.model, k, self.n_threads)
            self._lanes[k] = lane
        return lane

    def evaluate(self, params: np.ndarray, record_controls: bool = False) -> EpisodeBatch:
        """Simulate one episode per parameter vector, all together.

        Args:
            params: controller parameters (k, P), or one vector (P,).
            record_controls: also return the ctrl applied in every control block.

        Returns:
            The k episodes' fitness, displacement and contact onsets.

        Raises:
            ConfigError: ``params`` has the wrong shape or non-finite values.
        """
        p = checked_params(params, self.n_params, self.compiled.n_hinges)
        k = p.shape[0]
        if k == 0:
            empty = np.zeros(0)
            return EpisodeBatch(empty, empty, np.zeros(0, np.int64), self.height_penalty)

        s = self.settings
        cb = self.compiled
        lane = self._lane(k)
        lane.state[:] = self._settled
        lane.warning[...] = 0
        brain = Brain(self.layout, p)
        act = cb.actuator_ids
        x_start = lane.qpos[:, cb.core_qpos_adr].copy()
        ctrl = lane.ctrl[:, act].copy()  # the settle phase's: 0 unless settle_target_sd > 0
        before = np.broadcast_to(self._touch0, (k, cb.n_hinges))
        contacts = np.zeros(k, dtype=np.int64)
        failed = np.zeros(k, dtype=bool)
        controls = np.empty((k, s.n_updates, cb.n_hinges)) if record_controls else None

        done = 0
        block = 0
        while done < s.active_steps:
            nstep = min(s.control_every, s.active_steps - done)
            target = brain(self._observe(lane.qpos, lane.qvel))
            ctrl = np.clip(0.5 * ctrl + 0.5 * target, -CTRL_LIMIT, CTRL_LIMIT)
            lane.ctrl[:, act] = ctrl
            if controls is not None:
                controls[:, block, :] = ctrl
            block += 1
            buf = lane.buffer(nstep)
            try:
                lane.batch.rollout(nstep, record=("sensordata",), out=buf)
            except BatchError as exc:  # MuJoCo raised in some simulations: they failed
                failed[exc.ids] = True
            touch = touch_flags(buf["sensordata"], cb.contact_sensor_adr, self._paired)
            contacts += count_onsets(touch, before)
            before = touch[:, -1, :]
            done += nstep

        failed |= lane.warning[:, :, 1].any(axis=1)
        failed |= ~np.isfinite(lane.state).all(axis=1)
        displacement = lane.qpos[:, cb.core_qpos_adr] - x_start
        displacement = np.where(failed, np.nan, displacement)
        f = fitness(displacement, contacts, self.height_penalty, s)
        return EpisodeBatch(
            fitness=f,
            displacement=displacement,
            contacts=contacts,
            height_penalty=self.height_penalty,
            controls=controls,
        )

    def __call__(self, params: np.ndarray) -> np.ndarray:
        """Fitness (k,) of controllers (k, P): the batch ``evaluate`` callable learning uses."""
        return self.evaluate(params).fitness
