"""The settings of one episode (SPEC §2, §4), a frozen value with the paper's defaults."""

from __future__ import annotations

from dataclasses import dataclass

from lamarckctl.errors import ConfigError

__all__ = ["EpisodeSettings", "TIMESTEP_S"]

#: Physics time step in seconds [ARIEL] (SPEC §2). Episode lengths are step counts, never times.
TIMESTEP_S = 0.002


@dataclass(frozen=True)
class EpisodeSettings:
    """How one episode runs and is scored.

    Attributes:
        settle_steps: physics steps with ctrl = 0 before the controller starts (5.0 s).
        active_steps: physics steps under the controller (30.0 s).
        control_every: physics steps between controller updates (0.2 s, 5 Hz).
        clearance_m: height of the body's lowest point above the floor at spawn.
        contact_limit: more hinge–floor contact onsets than this give fitness −1.
        contact_cost: fitness subtracted per hinge–floor contact onset.
        joint_velocity_inputs: feed hinge velocities to the controller too (authors' variant).
    """

    settle_steps: int = 2500
    active_steps: int = 15000
    control_every: int = 100
    clearance_m: float = 0.01
    contact_limit: int = 200
    contact_cost: float = 0.005
    joint_velocity_inputs: bool = False

    def __post_init__(self) -> None:
        for name in ("settle_steps", "active_steps", "control_every", "contact_limit"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise ConfigError(f"{name} must be a non-negative integer, got {value!r}")
        if self.control_every < 1:
            raise ConfigError(f"control_every must be at least 1 step, got {self.control_every}")
        if self.active_steps < 1:
            raise ConfigError(f"active_steps must be at least 1, got {self.active_steps}")
        if not self.clearance_m >= 0:
            raise ConfigError(f"clearance_m must be >= 0 metres, got {self.clearance_m!r}")
        if not self.contact_cost >= 0:
            raise ConfigError(f"contact_cost must be >= 0, got {self.contact_cost!r}")

    @property
    def n_updates(self) -> int:
        """Controller updates per episode: at active step 0, ``control_every``, ... (ceil)."""
        return -(-self.active_steps // self.control_every)

    @property
    def steps_per_episode(self) -> int:
        """Physics steps of one episode, settle included."""
        return self.settle_steps + self.active_steps
