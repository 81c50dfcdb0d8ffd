"""The episode's fitness from what the episode measured (SPEC §4.4–4.7)."""

from __future__ import annotations

import numpy as np

from lamarckctl.body.modules import MODULE_BOXES, ModuleType
from lamarckctl.config import EpisodeSettings

__all__ = ["CORE_HALF_HEIGHT_M", "height_penalty", "fitness"]

#: Half the core's height: the spawn height of a core that is itself the body's lowest point is
#: ``clearance + 0.10`` m.
CORE_HALF_HEIGHT_M = MODULE_BOXES[ModuleType.CORE][0].half[2]


def height_penalty(spawn_height_m: float, clearance_m: float) -> float:
    """l = max(0, z₀ − z_flat) with z_flat = clearance + 0.10 m (SPEC §4.5).

    Args:
        spawn_height_m: z₀, the core centre's height at spawn.
        clearance_m: the spawn clearance of the body's lowest point.

    Returns:
        The extra height (metres) a body propped up by limbs below the core pays; 0 when flat.
    """
    return max(0.0, float(spawn_height_m) - (float(clearance_m) + CORE_HALF_HEIGHT_M))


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
