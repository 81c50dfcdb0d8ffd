"""The episode's fitness from what the episode measured (SPEC §4.4–4.7)."""

from __future__ import annotations

import numpy as np

from lamarckctl.body.modules import MODULE_BOXES, ModuleType
from lamarckctl.config import EpisodeSettings

__all__ = [
    "CORE_HALF_HEIGHT_M",
    "SPAWN_PENALTY_ABOVE_M",
    "SETTLE_SEED",
    "height_penalty",
    "settle_targets",
    "fitness",
]

#: Half the core's height: the spawn height of a core that is itself the body's lowest point is
#: ``clearance + 0.10`` m.
CORE_HALF_HEIGHT_M = MODULE_BOXES[ModuleType.CORE][0].half[2]


#: The authors' code charges the core's whole spawn height when it is above this (SPEC §12.1).
SPAWN_PENALTY_ABOVE_M = 0.21
#: The seed of the authors' one generator of settle targets (SPEC §12.1): a constant of that
#: rule, the same for every run, not a random stream of the run.
SETTLE_SEED = 42


def height_penalty(spawn_height_m: float, clearance_m: float, rule: str = "excess") -> float:
    """The height penalty l of a body (SPEC §4.5; ``spawn``: SPEC §12.1).

    Args:
        spawn_height_m: z₀, the core centre's height at spawn.
        clearance_m: the spawn clearance of the body's lowest point.
        rule: ``excess``: l = max(0, z₀ − z_flat) with z_flat = clearance + 0.10 m, the extra
            height a body propped up by limbs below the core pays (0 when flat); ``spawn``:
            l = z₀ whenever z₀ > 0.21 m, else 0 (the authors' code).

    Returns:
        l in metres.

    Raises:
        ValueError: an unknown rule.
    """
    z0 = float(spawn_height_m)
    if rule == "excess":
        return max(0.0, z0 - (float(clearance_m) + CORE_HALF_HEIGHT_M))
    if rule == "spawn":
        return z0 if z0 > SPAWN_PENALTY_ABOVE_M else 0.0
    raise ValueError(f"height penalty rule must be 'excess' or 'spawn', got {rule!r}")


def settle_targets(n_hinges: int, sd: float) -> np.ndarray:
    """The ctrl held during the settle phase, one per hinge in actuator (BFS) order.

    0 for every hinge when ``sd`` is 0 (SPEC §4.2); else N(0, sd²) draws of a generator seeded
    :data:`SETTLE_SEED`, made afresh for every body (the authors' code, SPEC §12.1), so the
    settle phase stays one fixed simulation per body, reused by every episode.
    """
    if sd == 0.0:
        return np.zeros(n_hinges)
    return np.random.Generator(np.random.PCG64(SETTLE_SEED)).normal(0.0, sd, size=n_hinges)


def fitness(
    displacement: np.ndarray,
    contacts: np.ndarray,
    penalty: float,
    settings: EpisodeSettings,
) -> np.ndarray:
    """f = −1 if c > limit, else d − l − cost·c (SPEC §4.7), element-wise.

    Args:
        displacement: d (k,), signed core displacement along +x over the active phase, metres;
            NaN for a failed simulation.
        contacts: c (k,), hinge–floor contact onsets in the active phase.
        penalty: l, the height penalty of the body.
        settings: the episode settings (contact limit and cost).

    Returns:
        Fitness (k,); NaN where the displacement is NaN (a failed simulation), even above the
        contact limit.
    """
    d = np.asarray(displacement, dtype=np.float64)
    c = np.asarray(contacts)
    f = d - penalty - settings.contact_cost * c
    f = np.where(c > settings.contact_limit, -1.0, f)
    return np.where(np.isnan(d), np.nan, f)
