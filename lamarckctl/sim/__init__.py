"""Simulation: the only package that imports mujoco.

A body becomes a MuJoCo model (:mod:`.model`, SPEC §1.1–2), compiled once with the ids the
simulator needs collected at compile time. An :class:`EpisodeRunner` (:mod:`.episode`, SPEC §4)
settles the body once and evaluates batches of controllers together on MuJoCo's batch engine,
returning fitness, displacement and hinge–floor contact onsets per candidate. How an episode
runs is the config's :class:`lamarckctl.config.EpisodeSettings` (its ``[episode]`` section).
"""

from lamarckctl.sim.episode import EpisodeBatch, EpisodeRunner
from lamarckctl.sim.fitness import fitness, height_penalty
from lamarckctl.sim.model import TIMESTEP_S, CompiledBody, build_model, build_spec, mjcf_xml
from lamarckctl.sim.observe import Observer, euler_from_quat

__all__ = [
    "TIMESTEP_S",
    "CompiledBody",
    "EpisodeBatch",
    "EpisodeRunner",
    "Observer",
    "build_model",
    "build_spec",
    "euler_from_quat",
    "fitness",
    "height_penalty",
    "mjcf_xml",
]
