"""Watching a robot: replay one episode step by step and render it offscreen.

:func:`play` simulates one episode exactly as :func:`~lamarckctl.sim.reference.reference_episode`
does (settle with ctrl = 0, then the controller every ``control_every`` steps) and yields the
simulation state at chosen steps, so a video shows the very episode that was scored.
:class:`Camera` and :func:`render_frames` turn states into RGB images with MuJoCo's offscreen
renderer. Headless machines need ``MUJOCO_GL=egl`` (or ``osmesa``) set before MuJoCo is imported.

Rendering adds only visual markers to the scene (a floor grid every 0.5 m and the start line
x = 0, in red), never to the model, so what is rendered is what was simulated.
"""

from __future__ import annotations

from collections.abc import Generator, Iterator
from dataclasses import dataclass

import mujoco
import numpy as np

from lamarckctl.brain.layout import BrainLayout
from lamarckctl.brain.network import Brain
from lamarckctl.config import EpisodeSettings
from lamarckctl.errors import SimulationError
from lamarckctl.sim.model import CTRL_LIMIT, TIMESTEP_S, CompiledBody
from lamarckctl.sim.observe import Observer

__all__ = ["Frame", "Camera", "play", "settle", "render_frames", "frame_every"]


@dataclass(frozen=True)
class Frame:
    """One moment of a replayed episode.

    Attributes:
        step: active-phase step reached (0 = just after settling).
        x_m: the core's x position (metres).
        displacement_m: x now minus x at the start of the active phase.
    """

    step: int
    x_m: float
    displacement_m: float


def settle(compiled: CompiledBody, settings: EpisodeSettings) -> mujoco.MjData:
    """A fresh simulation of ``compiled`` after the settle phase (SPEC §4.2, §12.1)."""
    from lamarckctl.sim.fitness import settle_targets

    data = mujoco.MjData(compiled.model)
    data.ctrl[compiled.actuator_ids] = settle_targets(compiled.n_hinges, settings.settle_target_sd)
    for _ in range(settings.settle_steps):
        mujoco.mj_step(compiled.model, data)
    if data.warning.number.any():
        raise SimulationError("the body became unstable while settling; it cannot be shown")
    return data


def play(
    compiled: CompiledBody,
    params: np.ndarray | None,
    settings: EpisodeSettings,
    every: int = 1,
    max_steps: int | None = None,
) -> Generator[tuple[Frame, mujoco.MjData], None, None]:
    """Replay one episode, yielding the state after settling and then every ``every`` steps.

    The last active step is always yielded. The yielded ``MjData`` is the live simulation: read
    or render it before advancing the iterator.

    Args:
        compiled: the compiled body.
        params: controller parameters (P,); None holds ctrl at 0 (the settled body standing).
        settings: episode settings (settle and active step counts, control period).
        every: physics steps between yielded frames (≥ 1).
        max_steps: stop after this many active steps (default: the whole active phase).

    Raises:
        SimulationError: the simulation became unstable.
    """
    if every < 1:
        raise ValueError(f"every must be at least 1 step, got {every}")
    m = compiled.model
    data = settle(compiled, settings)
    h = compiled.n_hinges
    brain = None
    if params is not None:
        layout = BrainLayout(h, settings.joint_velocity_inputs)
        brain = Brain(layout, np.asarray(params, dtype=np.float64).reshape(1, -1))
    observe = Observer(compiled, settings.joint_velocity_inputs)
    adr = compiled.core_qpos_adr
    x_start = float(data.qpos[adr])
    n = settings.active_steps if max_steps is None else min(max_steps, settings.active_steps)
    yield Frame(0, x_start, 0.0), data
    ctrl = data.ctrl[compiled.actuator_ids].copy()  # the settle phase's (0 by default)
    for t in range(n):
        # Same order of operations as the reference episode: control, then step.
        if brain is not None and t % settings.control_every == 0:
            target = brain(observe(data.qpos[None, :], data.qvel[None, :]))[0]
            ctrl = np.clip(0.5 * ctrl + 0.5 * target, -CTRL_LIMIT, CTRL_LIMIT)
            data.ctrl[compiled.actuator_ids] = ctrl
        mujoco.mj_step(m, data)
        if data.warning.number.any():
            raise SimulationError(f"the simulation became unstable at active step {t + 1}")
        if (t + 1) % every == 0 or t + 1 == n:
            x = float(data.qpos[adr])
            yield Frame(t + 1, x, x - x_start), data


def frame_every(fps: float) -> int:
    """Physics steps between video frames for ``fps`` frames per simulated second (≥ 1)."""
    if not fps > 0:
        raise ValueError(f"fps must be positive, got {fps}")
    return max(1, round(1.0 / (fps * TIMESTEP_S)))


@dataclass(frozen=True)
class Camera:
    """A camera that follows the core from a fixed direction.

    Attributes:
        distance_m: distance from the core.
        elevation_deg: angle above the horizon, negative looks down.
        azimuth_deg: direction around the vertical axis (90 looks along +y).
        width: image width in pixels.
        height: image height in pixels.
    """

    distance_m: float = 1.6
    elevation_deg: float = -25.0
    azimuth_deg: float = 135.0
    width: int = 640
    height: int = 480


_GRID_STEP_M = 0.5
_GRID_HALF_M = 10.0
_GRID_RGBA = np.array([0.55, 0.55, 0.55, 1.0], dtype=np.float32)
_START_RGBA = np.array([0.85, 0.15, 0.15, 1.0], dtype=np.float32)


def _add_line(scene: mujoco.MjvScene, x: float, y: float, along_x: bool, rgba: np.ndarray) -> None:
    if scene.ngeom >= scene.maxgeom:
        return
    half = (_GRID_HALF_M, 0.004, 0.0005) if along_x else (0.004, _GRID_HALF_M, 0.0005)
    mujoco.mjv_initGeom(
        scene.geoms[scene.ngeom],
        mujoco.mjtGeom.mjGEOM_BOX,
        np.array(half),
        np.array([x, y, 0.0006]),
        np.eye(3).ravel(),
        rgba,
    )
    scene.ngeom += 1


def _add_grid(scene: mujoco.MjvScene, centre_x: float, centre_y: float) -> None:
    """Floor lines every 0.5 m around the core, and the start line x = 0 in red."""
    cx = round(centre_x / _GRID_STEP_M) * _GRID_STEP_M
    cy = round(centre_y / _GRID_STEP_M) * _GRID_STEP_M
    k = int(_GRID_HALF_M / _GRID_STEP_M)
    for i in range(-k, k + 1):
        x = cx + i * _GRID_STEP_M
        if abs(x) > 1e-9:
            _add_line(scene, x, cy, False, _GRID_RGBA)
        _add_line(scene, cx, cy + i * _GRID_STEP_M, True, _GRID_RGBA)
    _add_line(scene, 0.0, cy, False, _START_RGBA)


def render_frames(
    compiled: CompiledBody,
    states: Iterator[tuple[Frame, mujoco.MjData]],
    camera: Camera | None = None,
) -> Generator[tuple[Frame, np.ndarray], None, None]:
    """Render each state of ``states`` (e.g. from :func:`play`) as an RGB image.

    Args:
        compiled: the compiled body the states belong to.
        states: (frame, data) pairs.
        camera: where to look from; the default follows the core.

    Yields:
        (frame, image) with image (height, width, 3) uint8.

    Raises:
        SimulationError: no offscreen OpenGL context could be created (set MUJOCO_GL=egl).
    """
    cam = camera if camera is not None else Camera()
    try:
        renderer = mujoco.Renderer(compiled.model, cam.height, cam.width)
    except Exception as exc:  # the GL back ends raise several types
        raise SimulationError(
            f"cannot render offscreen ({type(exc).__name__}: {exc}); "
            "set MUJOCO_GL=egl (or osmesa) before starting lamarckctl"
        ) from None
    view = mujoco.MjvCamera()
    view.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    view.trackbodyid = compiled.core_body_id
    view.distance = cam.distance_m
    view.elevation = cam.elevation_deg
    view.azimuth = cam.azimuth_deg
    adr = compiled.core_qpos_adr
    try:
        for frame, data in states:
            renderer.update_scene(data, camera=view)
            _add_grid(renderer.scene, float(data.qpos[adr]), float(data.qpos[adr + 1]))
            yield frame, renderer.render().copy()
    finally:
        renderer.close()
