"""Which physics engine simulates an episode: MuJoCo's C engine, or MuJoCo Warp (extra ``gpu``).

The config's ``episode.physics`` (``learn``/``run``/``bench learn --physics``) names it:

- ``mujoco`` (default): :class:`~lamarckctl.sim.episode.EpisodeRunner`, MuJoCo's C engine in
  float64, the candidates of a batch on C threads;
- ``warp``: :class:`~lamarckctl.sim.warp_engine.WarpEpisodeRunner`, MuJoCo Warp in float32, the
  candidates of a batch as the worlds of one Warp batch, on a GPU when there is one, else on
  Warp's CPU device (docs/gpu.md).

Both give the same episode (SPEC §4) and the same :class:`~lamarckctl.sim.episode.EpisodeBatch`;
the numbers differ by float32 drift (docs/gpu.md, "What differs"), so a run records its engine
as part of its arithmetic and never mixes the two. This module imports neither Warp nor MuJoCo
until a runner is built, so the default install never needs the extra.
"""

from __future__ import annotations

import importlib.util
from typing import TYPE_CHECKING

from lamarckctl.errors import ConfigError

if TYPE_CHECKING:
    from lamarckctl.body.tree import Body
    from lamarckctl.config import EpisodeSettings
    from lamarckctl.sim.episode import EpisodeRunner
    from lamarckctl.sim.warp_engine import WarpEpisodeRunner

__all__ = ["PHYSICS", "GPU_EXTRA", "warp_installed", "require_physics", "make_runner"]

#: The engines ``episode.physics`` names.
PHYSICS: tuple[str, ...] = ("mujoco", "warp")
#: How to install the warp engine.
GPU_EXTRA = "pip install 'lamarckctl[gpu]'"


def warp_installed() -> bool:
    """Whether MuJoCo Warp and Warp are importable here (found, not imported)."""
    return all(importlib.util.find_spec(m) is not None for m in ("warp", "mujoco_warp"))


def require_physics(physics: str) -> None:
    """Refuse an engine this installation cannot run.

    Raises:
        ConfigError: an unknown engine, or ``warp`` without the ``gpu`` extra installed.
    """
    if physics not in PHYSICS:
        raise ConfigError(f"--physics: must be one of {', '.join(PHYSICS)}, got {physics!r}")
    if physics == "warp" and not warp_installed():
        raise ConfigError(f"--physics warp needs MuJoCo Warp, which is not installed: {GPU_EXTRA}")


def make_runner(
    body: Body, settings: EpisodeSettings, n_threads: int = 1, n_worlds: int | None = None
) -> EpisodeRunner | WarpEpisodeRunner:
    """The episode runner of ``settings.physics`` for ``body`` (compiled and settled).

    Args:
        body: the body (at least one hinge).
        settings: the episode settings; ``physics`` picks the engine.
        n_threads: C threads over a batch (``mujoco``); not used by ``warp`` (the device
            runs the batch).
        n_worlds: worlds of a warp batch (the CMA-ES population: one compiled size per
            lifetime); None = the first batch's size. Not used by ``mujoco``.

    Raises:
        ConfigError: the engine is not installed (see :func:`require_physics`).
        SimulationError: the model does not compile, the settle phase is unstable, or (warp)
            the device cannot be used.
    """
    require_physics(settings.physics)
    if settings.physics == "warp":
        from lamarckctl.sim.warp_engine import WarpEpisodeRunner

        return WarpEpisodeRunner(body, settings, n_worlds=n_worlds)
    from lamarckctl.sim.episode import EpisodeRunner

    return EpisodeRunner(body, settings, n_threads=n_threads)
