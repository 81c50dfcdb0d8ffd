"""Episodes of one body on MuJoCo Warp: the candidates of a batch as the worlds of one device batch.

The same episode as :class:`~lamarckctl.sim.episode.EpisodeRunner` (SPEC §4), on MuJoCo Warp
(``mujoco_warp``, extra ``gpu``) in float32:

- **Settle once.** The settle phase (ctrl = 0 or the fixed targets, the same for every candidate)
  is simulated once per body by MuJoCo's C engine, exactly as the C engine's runner does, and its
  integration state is copied into every world. So both engines start the active phase from the
  same bits, and a difference between them is the active phase's alone.
- **Active phase on the device.** The k candidates of a batch are k worlds of one
  ``mujoco_warp.Data`` sharing the body's model. At active steps 0, ``control_every``, ... the
  controllers run once on the host as one batched numpy pass (float64) on the worlds' qpos and
  qvel, and ``ctrl ← clip(0.5·ctrl + 0.5·net(state), ±π/2)``; the block's steps then run on the
  device with ctrl held. On a CUDA device a block is one captured graph, launched again for
  every block of that length.
- **Contact onsets on the device, every step.** After every physics step a kernel reads each
  hinge's two contact sensors (stator and rotor against the floor, as in the C model), sets the
  hinge's touch flag and counts an onset where it touches and did not on the step before. The
  flags start from the last settle step's (so a hinge resting on the floor is not an onset).
- **Failure.** A world whose accelerations go bad (MuJoCo Warp's ``BADQACC``, the C engine's
  ``mjWARN_BADQACC``) or whose state is not finite gets NaN displacement and NaN fitness.
- **Buffers from the body.** Contacts and constraint rows are allocated per world from the
  body's boxes (:func:`buffer_sizes`); a world that needs more (MuJoCo Warp's overflow flags)
  is a :class:`~lamarckctl.errors.SimulationError` naming the body, never a silent truncation.

Warp compiles its kernels for a model's sizes (degrees of freedom, buffer sizes) the first time
it meets them (about a minute on the CPU device for the first body, 10-30 s for a new size)
and caches them on disk (``WARP_CACHE_PATH``). A runner simulates a fixed number of worlds
(``n_worlds``, by default the size of the first batch it is given; a lifetime passes its CMA-ES
population): a smaller batch fills the spare worlds with copies of its first candidate, a larger
one runs in chunks, so a lifetime has one device batch shape (one set of CUDA graphs). Per-world
results do not depend on that padding.

Same inputs give the same bits on the same device with the same ``n_worlds`` (MuJoCo Warp is
deterministic on the CPU device; on a GPU with ``opt.deterministic``, set here).
"""

from __future__ import annotations

import dataclasses
import threading
from typing import Any

import mujoco
import numpy as np
import warp as wp

wp.config.log_level = wp.LOG_WARNING  # no "module load" lines on stdout (``--json``)
import mujoco_warp as mjw  # noqa: E402

from lamarckctl.body.tree import Body  # noqa: E402
from lamarckctl.config import EpisodeSettings  # noqa: E402
from lamarckctl.errors import ConfigError, SimulationError  # noqa: E402
from lamarckctl.sim.episode import (  # noqa: E402
    STATE_SPEC,
    EpisodeBatch,
    EpisodeRunner,
    checked_params,
)
from lamarckctl.sim.fitness import fitness  # noqa: E402
from lamarckctl.sim.model import CTRL_LIMIT  # noqa: E402

__all__ = ["WarpEpisodeRunner", "buffer_sizes", "device_info", "BUFFER_OVERFLOWS", "PROBE_WORLDS"]

#: Worlds of the fingerprint's probe (and of the warp tests, which share its body and sizes).
PROBE_WORLDS = 4

_OVF = mjw.OverflowType
#: Overflow flags that mean a buffer was too small: an error naming the body.
BUFFER_OVERFLOWS = int(
    _OVF.NEFC | _OVF.NJMAX_NNZ | _OVF.BROADPHASE | _OVF.NARROWPHASE | _OVF.CCD | _OVF.HFIELD
)
#: The flag of a world gone unstable: a failed candidate (NaN), as in the C engine.
BAD_QACC = int(_OVF.BADQACC)

#: Contacts a box can make with the floor (MuJoCo's plane-box collision: four corners at most).
_FLOOR_CONTACTS_PER_BOX = 4
#: Contacts of one touching pair of boxes (box-box collision: at most eight).
_BOX_PAIR_CONTACTS = 8
#: Constraint rows per contact: condim 3, pyramidal friction cone, 2·(condim − 1).
_ROWS_PER_CONTACT = 4

_init_lock = threading.Lock()
#: Held while a batch runs on the device. Warp's current device and stream are the process's,
#: not a thread's (``ScopedDevice``/``ScopedStream`` set them for every thread), so lifetimes in
#: threads of one process (``local:NxT``, ``dask worker --nthreads T``) take turns on the
#: device, one batch at a time; overlap comes from several worker processes.
_device_lock = threading.RLock()


def _init() -> None:
    with _init_lock:
        wp.init()


def device_info(device: str | None = None) -> dict[str, str]:
    """The Warp device a runner would use: alias (``cpu``, ``cuda:0``), name and architecture."""
    _init()
    d = wp.get_device(device) if device else wp.get_preferred_device()
    arch = f"sm_{d.arch}" if d.is_cuda else "cpu"
    return {"device": str(d.alias), "name": str(d.name), "arch": arch}


def _pow2(n: int) -> int:
    return 1 << max(0, int(n) - 1).bit_length()


def buffer_sizes(n_boxes: int) -> tuple[int, int]:
    """Contacts and constraint rows per world for a body of ``n_boxes`` colliding boxes.

    Every box on the floor at once (4 contacts each) and as many touching box pairs as boxes
    (8 contacts each: a box pressed against two neighbours, which a tree of modules allows), 4
    rows per contact (nothing else makes constraints: no limits, equalities or friction loss).
    Rounded up to powers of two, so bodies of similar size share Warp's compiled kernels.

    Returns:
        (nconmax, njmax).
    """
    ncon = n_boxes * (_FLOOR_CONTACTS_PER_BOX + _BOX_PAIR_CONTACTS)
    nconmax = _pow2(ncon)
    return nconmax, _pow2(nconmax * _ROWS_PER_CONTACT)


@wp.kernel
def _count_onsets(
    sensordata: wp.array2d(dtype=float),  # type: ignore[valid-type]
    adr: wp.array2d(dtype=int),  # type: ignore[valid-type]
    touch: wp.array2d(dtype=int),  # type: ignore[valid-type]
    onsets: wp.array(dtype=int),  # type: ignore[valid-type]
) -> None:
    world, hinge = wp.tid()  # type: ignore[misc]
    now = 0
    if sensordata[world, adr[hinge, 0]] > 0.0 or sensordata[world, adr[hinge, 1]] > 0.0:
        now = 1
    if now == 1 and touch[world, hinge] == 0:
        wp.atomic_add(onsets, world, 1)
    touch[world, hinge] = now


def _arrays(obj: Any, prefix: str = "") -> dict[str, Any]:
    """Every Warp array of a ``mujoco_warp.Data`` (nested structs included), by dotted name."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name, None)
        if isinstance(value, wp.array):
            out[prefix + f.name] = value
        elif dataclasses.is_dataclass(value) and not isinstance(value, type):
            out.update(_arrays(value, f"{prefix}{f.name}."))
    return out


class _Lane:
    """n worlds on the device: the working data, the settled template, the onset counters."""

    def __init__(self, runner: WarpEpisodeRunner, n: int) -> None:
        cb = runner.compiled
        nconmax, njmax = runner.buffers
        device = runner.device
        with _device_lock, wp.ScopedDevice(device):
            self.data = mjw.put_data(
                cb.model, runner._settled_data, nworld=n, nconmax=nconmax, njmax=njmax
            )
            self.template = mjw.put_data(
                cb.model, runner._settled_data, nworld=n, nconmax=nconmax, njmax=njmax
            )
            self.touch0 = wp.array(
                np.broadcast_to(runner._touch0.astype(np.int32), (n, cb.n_hinges)).copy(),
                dtype=int,
            )
            self.touch = wp.zeros((n, cb.n_hinges), dtype=int)
            self.onsets = wp.zeros(n, dtype=int)
            self.stream = wp.Stream(device) if wp.get_device(device).is_cuda else None
        self._copies = [
            (dst, _arrays(self.template)[name]) for name, dst in _arrays(self.data).items()
        ]
        self.n = n
        self.graphs: dict[int, Any] = {}

    def reset(self) -> None:
        """Every world back to the settled state, every flag and counter to its start."""
        for dst, src in self._copies:
            wp.copy(dst, src)
        wp.copy(self.touch, self.touch0)
        self.onsets.zero_()


class WarpEpisodeRunner:
    """Runs episodes of one body on MuJoCo Warp: settle once, then batches on the device.

    The interface of :class:`~lamarckctl.sim.episode.EpisodeRunner` (``evaluate``, calling it,
    ``n_params``, ``settled_state``, ``compiled``, ``height_penalty``).

    Args:
        body: the body; it needs at least one hinge.
        settings: episode settings (``physics`` is not read: this runner is the warp engine).
        n_worlds: worlds simulated at once; None = the size of the first batch.
        device: a Warp device (``cpu``, ``cuda:0``); None = Warp's preferred one (a GPU when
            there is one).

    Raises:
        ConfigError: the body has no hinge, or ``n_worlds`` < 1.
        SimulationError: the model does not compile or the settle phase is unstable.
    """

    def __init__(
        self,
        body: Body,
        settings: EpisodeSettings | None = None,
        n_worlds: int | None = None,
        device: str | None = None,
    ) -> None:
        if n_worlds is not None and (not isinstance(n_worlds, int) or n_worlds < 1):
            raise ConfigError(f"n_worlds must be an integer >= 1, got {n_worlds!r}")
        _init()
        # The C runner compiles the model and simulates the settle phase: the same bits as the
        # C engine's episodes start from.
        self._c = EpisodeRunner(body, settings, n_threads=1)
        self.settings = self._c.settings
        self.body = body
        self.compiled = self._c.compiled
        self.layout = self._c.layout
        self.height_penalty = self._c.height_penalty
        self._observe = self._c._observe
        self._touch0 = self._c._touch0
        self.device = str(wp.get_device(device).alias if device else wp.get_preferred_device())
        self.n_worlds = n_worlds
        self.buffers = buffer_sizes(len(self.compiled.box_geoms))
        m = self.compiled.model
        self._settled_data = mujoco.MjData(m)
        mujoco.mj_setState(m, self._settled_data, self._c.settled_state, STATE_SPEC)
        with _device_lock, wp.ScopedDevice(self.device):
            self._model = mjw.put_model(m)
            self._model.opt.warn_overflow = 0  # flags still set; no prints on stdout
            if wp.get_device(self.device).is_cuda:
                self._model.opt.deterministic = True
            self._adr = wp.array(self.compiled.contact_sensor_adr.astype(np.int32), dtype=int)
        self._lanes: dict[int, _Lane] = {}

    @property
    def settled_state(self) -> np.ndarray:
        """A copy of the integration state after the settle phase (``STATE_SPEC``, float64)."""
        return self._c.settled_state

    @property
    def n_params(self) -> int:
        """P, the length of a controller's parameter vector."""
        return self.layout.n_params

    def _lane(self, n: int) -> _Lane:
        lane = self._lanes.get(n)
        if lane is None:
            lane = _Lane(self, n)
            self._lanes[n] = lane
        return lane

    # -- active phase ------------------------------------------------------------------------
    def evaluate(self, params: np.ndarray, record_controls: bool = False) -> EpisodeBatch:
        """Simulate one episode per parameter vector on the device.

        Args:
            params: controller parameters (k, P), or one vector (P,).
            record_controls: also return the ctrl applied in every control block.

        Returns:
            The k episodes' fitness, displacement and contact onsets.

        Raises:
            ConfigError: ``params`` has the wrong shape or non-finite values.
            SimulationError: a world needed more contacts or constraint rows than the body's
                buffers hold.
        """
        p = checked_params(params, self.n_params, self.compiled.n_hinges)
        k = p.shape[0]
        if k == 0:
            empty = np.zeros(0)
            return EpisodeBatch(empty, empty, np.zeros(0, np.int64), self.height_penalty)
        if self.n_worlds is None:
            self.n_worlds = k
        n = self.n_worlds
        parts = [self._chunk(p[i : i + n], n, record_controls) for i in range(0, k, n)]
        controls = None
        if record_controls:
            controls = np.concatenate([c for *_, c in parts if c is not None])
        displacement = np.concatenate([d for d, _, _ in parts])
        contacts = np.concatenate([c for _, c, _ in parts])
        f = fitness(displacement, contacts, self.height_penalty, self.settings)
        return EpisodeBatch(
            fitness=f,
            displacement=displacement,
            contacts=contacts,
            height_penalty=self.height_penalty,
            controls=controls,
        )

    def _chunk(
        self, p: np.ndarray, n: int, record_controls: bool
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Up to n candidates on a lane of n worlds (spare worlds copy candidate 0)."""
        from lamarckctl.brain.network import Brain

        k = p.shape[0]
        if k < n:
            p = np.concatenate([p, np.broadcast_to(p[:1], (n - k, p.shape[1]))])
        s, cb = self.settings, self.compiled
        lane = self._lane(n)
        brain = Brain(self.layout, p)
        act = cb.actuator_ids
        with _device_lock, wp.ScopedDevice(self.device), wp.ScopedStream(lane.stream):
            self._capture(lane)
            lane.reset()
            qpos = lane.data.qpos.numpy().astype(np.float64)
            qvel = lane.data.qvel.numpy().astype(np.float64)
            x_start = qpos[:, cb.core_qpos_adr].copy()
            ctrl_all = lane.data.ctrl.numpy().astype(np.float64)
            ctrl = ctrl_all[:, act].copy()
            controls = np.empty((n, s.n_updates, cb.n_hinges)) if record_controls else None
            done = block = 0
            while done < s.active_steps:
                nstep = min(s.control_every, s.active_steps - done)
                target = brain(self._observe(qpos, qvel))
                ctrl = np.clip(0.5 * ctrl + 0.5 * target, -CTRL_LIMIT, CTRL_LIMIT)
                ctrl_all[:, act] = ctrl
                lane.data.ctrl.assign(ctrl_all.astype(np.float32))
                if controls is not None:
                    controls[:, block, :] = ctrl
                block += 1
                self._steps(lane, nstep)
                overflow = lane.data.overflow.numpy()
                if (overflow & BUFFER_OVERFLOWS).any():
                    self._overflowed(overflow)
                qpos = lane.data.qpos.numpy().astype(np.float64)
                qvel = lane.data.qvel.numpy().astype(np.float64)
                done += nstep
            contacts = lane.onsets.numpy().astype(np.int64)
        failed = (overflow & BAD_QACC) != 0
        failed |= ~(np.isfinite(qpos).all(axis=1) & np.isfinite(qvel).all(axis=1))
        displacement = np.where(failed, np.nan, qpos[:, cb.core_qpos_adr] - x_start)
        out_controls = None if controls is None else controls[:k]
        return displacement[:k], contacts[:k], out_controls

    def _steps(self, lane: _Lane, nstep: int) -> None:
        """``nstep`` physics steps of every world, counting onsets after each one."""
        graph = lane.graphs.get(nstep)
        if graph is not None:
            wp.capture_launch(graph, stream=lane.stream)
            return
        for _ in range(nstep):
            self._one_step(lane)

    def _capture(self, lane: _Lane) -> None:
        """On a CUDA device, capture each block length of the episode as one graph.

        Called before the lane is reset: the warm-up step (a capture cannot compile kernels)
        changes the state, and a capture itself records launches without running them.
        """
        if lane.stream is None:
            return
        s = self.settings
        lengths = {min(s.control_every, s.active_steps - b * s.control_every)
                   for b in range(s.n_updates)}  # fmt: skip
        missing = sorted(n for n in lengths if n not in lane.graphs)
        if not missing:
            return
        self._one_step(lane)
        for nstep in missing:
            with wp.ScopedCapture(stream=lane.stream) as capture:
                for _ in range(nstep):
                    self._one_step(lane)
            lane.graphs[nstep] = capture.graph

    def _one_step(self, lane: _Lane) -> None:
        mjw.step(self._model, lane.data)
        wp.launch(
            _count_onsets,
            dim=(lane.n, self.compiled.n_hinges),
            inputs=[lane.data.sensordata, self._adr, lane.touch, lane.onsets],
        )

    def _overflowed(self, overflow: np.ndarray) -> None:
        bits = int(np.bitwise_or.reduce(overflow & BUFFER_OVERFLOWS))
        names = [f.name for f in _OVF if f.value and (f.value & (f.value - 1)) == 0 and bits & f]
        nconmax, njmax = self.buffers
        raise SimulationError(
            f"body {self.body.hash[:12]} overflowed MuJoCo Warp's buffers "
            f"({', '.join(str(x) for x in names)}; {nconmax} contacts and {njmax} constraint rows "
            "per world, sized from its boxes): its episodes cannot be trusted; report this body"
        )

    def __call__(self, params: np.ndarray) -> np.ndarray:
        """Fitness (k,) of controllers (k, P): the batch ``evaluate`` callable learning uses."""
        return self.evaluate(params).fitness
