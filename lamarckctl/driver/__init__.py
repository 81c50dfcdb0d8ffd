"""The run loop: the only code that talks to both the store and the workers (STYLE).

:class:`Driver` runs several runs on shared workers; :class:`RunLoop` is one run's evolution
between store and workers; :mod:`.setup` finds or creates the store, experiment and runs that
a command asks for. Progress goes to a :class:`Progress` (the CLI draws it).

The names below are imported when first used: a command that only reads the store
(``inspect runs`` uses :mod:`.watch`) need not import the workers and everything they run.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lamarckctl.driver.driver import Driver, RunOutcome
    from lamarckctl.driver.liveness import HEARTBEAT_S, STALE_AFTER_S, holder_is_gone
    from lamarckctl.driver.progress import NullProgress, Progress
    from lamarckctl.driver.run_loop import RunLoop, standing

__all__ = [
    "HEARTBEAT_S",
    "STALE_AFTER_S",
    "Driver",
    "NullProgress",
    "Progress",
    "RunLoop",
    "RunOutcome",
    "holder_is_gone",
    "standing",
]

_HOME = {
    "HEARTBEAT_S": "liveness",
    "STALE_AFTER_S": "liveness",
    "Driver": "driver",
    "RunOutcome": "driver",
    "holder_is_gone": "liveness",
    "NullProgress": "progress",
    "Progress": "progress",
    "RunLoop": "run_loop",
    "standing": "run_loop",
}


def __getattr__(name: str) -> Any:
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_HOME[name]}"), name)
