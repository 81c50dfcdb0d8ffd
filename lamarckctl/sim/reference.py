"""A plain one-candidate episode, step by step in Python: the engine's oracle and naive baseline.

:func:`reference_episode` follows SPEC §4 in the most direct way: one ``MjData``, the settle
phase simulated every time, one ``mj_step`` call per physics step, a Python control hook before
every step (it runs the controller when the step index is a multiple of ``control_every``), and
contact onsets from either MuJoCo's contact sensors (``contacts="sensor"``, bit-identical to
:class:`~lamarckctl.sim.episode.EpisodeRunner`) or a Python scan of the contact list
(``contacts="scan"``, the naive loop of the benchmark). Tests compare the batched engine against
it; nothing in a run uses it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from lamarckctl.body.tree import Body, path_name
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.brain.network import Brain
from lamarckctl.config import EpisodeSettings
from lamarckctl.errors import ConfigError
from lamarckctl.sim.episode import EpisodeBatch, touch_flags
from lamarckctl.sim.fitness import fitness, height_penalty, settle_targets
from lamarckctl.sim.model import CTRL_LIMIT, CompiledBody, build_model
from lamarckctl.sim.observe import Observer

__all__ = ["reference_episode", "hinge_of_geom"]


def hinge_of_geom(compiled: CompiledBody) -> np.ndarray:
    """For every geom, the BFS index of the hinge module it belongs to, else −1 (ngeom,)."""
    m = compiled.model
    owner = np.full(m.ngeom, -1, dtype=np.int64)
    hinge_bodies: dict[int, int] = {}
    for j, path in enumerate(compiled.hinge_paths):
        name = path_name(path)
        hinge_bodies[int(m.body(name).id)] = j
        hinge_bodies[int(m.body(f"{name}_rotor").id)] = j
    for g in range(m.ngeom):
        owner[g] = hinge_bodies.get(int(m.geom_bodyid[g]), -1)
    return owner


def reference_episode(
    body: Body,
    params: np.ndarray,
    settings: EpisodeSettings | None = None,
    contacts: str = "sensor",
    compiled: CompiledBody | None = None,
) -> EpisodeBatch:
    """One episode of one controller, simulated step by step.

    Args:
        body: the body (at least one hinge).
        params: one controller's parameters (P,).
        settings: episode settings.
        contacts: ``"sensor"`` (MuJoCo contact sensors) or ``"scan"`` (Python scan of
            ``MjData.contact`` after every step).
        compiled: a compiled model of ``body`` to reuse (built when omitted).

    Returns:
        An :class:`EpisodeBatch` of one episode.
    """
    s = settings if settings is not None else EpisodeSettings()
    if contacts not in ("sensor", "scan"):
        raise ConfigError(f"contacts must be 'sensor' or 'scan', got {contacts!r}")
    cb = compiled if compiled is not None else build_model(body, s.clearance_m)
    layout = BrainLayout(body.n_hinges, s.joint_velocity_inputs)
    brain = Brain(layout, np.asarray(params, dtype=np.float64).reshape(1, -1))
    observe = Observer(cb, s.joint_velocity_inputs)
    m = cb.model
    d = mujoco.MjData(m)
    owner = hinge_of_geom(cb)
    floor = cb.floor_geom_id
    h = cb.n_hinges

    def touching() -> np.ndarray:
        if contacts == "sensor":
            return touch_flags(d.sensordata, cb.contact_sensor_adr)
        flags = np.zeros(h, dtype=bool)
        for i in range(d.ncon):
            g1, g2 = d.contact.geom[i]
            other = g2 if g1 == floor else g1 if g2 == floor else -1
            if other >= 0 and owner[other] >= 0:
                flags[owner[other]] = True
        return flags

    before = np.zeros(h, dtype=bool)
    d.ctrl[cb.actuator_ids] = settle_targets(h, s.settle_target_sd)
    for _ in range(s.settle_steps):
        mujoco.mj_step(m, d)
        before = touching()
    if d.warning.number.any():
        return _failed(cb, s)

    x_start = float(d.qpos[cb.core_qpos_adr])
    ctrl = d.ctrl[cb.actuator_ids].copy()  # the settle phase's targets (0 by default)
    n_onsets = 0
    for t in range(s.active_steps):
        if t % s.control_every == 0:
            target = brain(observe(d.qpos[None, :], d.qvel[None, :]))[0]
            ctrl = np.clip(0.5 * ctrl + 0.5 * target, -CTRL_LIMIT, CTRL_LIMIT)
            d.ctrl[cb.actuator_ids] = ctrl
        mujoco.mj_step(m, d)
        now = touching()
        n_onsets += int((now & ~before).sum())
        before = now
        if d.warning.number.any():
            return _failed(cb, s)

    disp = np.array([float(d.qpos[cb.core_qpos_adr]) - x_start])
    c = np.array([n_onsets], dtype=np.int64)
    pen = height_penalty(cb.spawn_height_m, s.clearance_m, s.height_penalty)
    return EpisodeBatch(fitness(disp, c, pen, s), disp, c, pen)


def _failed(cb: CompiledBody, s: EpisodeSettings) -> EpisodeBatch:
    pen = height_penalty(cb.spawn_height_m, s.clearance_m, s.height_penalty)
    nan = np.array([np.nan])
    return EpisodeBatch(nan, nan, np.zeros(1, np.int64), pen)
