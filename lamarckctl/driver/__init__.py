"""The run loop: the only code that talks to both the store and the workers (STYLE).

:class:`Driver` runs several runs on shared workers; :class:`RunLoop` is one run's evolution
between store and workers; :mod:`.setup` finds or creates the store, experiment and runs that
a command asks for. Progress goes to a :class:`Progress` (the CLI draws it).
"""

from lamarckctl.driver.driver import HEARTBEAT_S, STALE_AFTER_S, Driver, RunOutcome, holder_is_gone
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
