"""Is a run's driver alive: its heartbeat and, on the same machine, its process.

Kept apart from :mod:`.driver` so that a reader (``inspect runs``, :mod:`.watch`) can tell a dead
driver from a live one without importing the run loop and the workers.
"""

from __future__ import annotations

import os
import socket
from datetime import UTC, datetime

from lamarckctl.store.runrecords import RunRecord, RunStatus

__all__ = ["HEARTBEAT_S", "STALE_AFTER_S", "holder_is_gone", "is_abandoned"]

#: Seconds between heartbeats of a held run.
HEARTBEAT_S = 10.0
#: A heartbeat older than this means the driver holding the run is dead.
STALE_AFTER_S = 120.0


def holder_is_gone(run: RunRecord, host: str | None = None) -> bool:
    """True when a ``running`` run's driver is known dead: same host and its process is gone.

    A driver killed with SIGKILL leaves its run ``running``; on the same machine its pid tells
    at once that nobody holds it any more (elsewhere, the heartbeat ages out).
    """
    if run.status is not RunStatus.RUNNING or run.driver_pid is None:
        return False
    if run.driver_host != (host or socket.gethostname()):
        return False
    if run.driver_pid == os.getpid():
        return False
    try:
        os.kill(run.driver_pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return False


def is_abandoned(run: RunRecord, now: datetime | None = None) -> bool:
    """A ``running`` run whose driver is gone: a dead pid on this host, or a stale heartbeat."""
    if run.status is not RunStatus.RUNNING:
        return False
    if holder_is_gone(run):
        return True
    if run.heartbeat_at is None:
        return True
    age = ((now or datetime.now(UTC)) - run.heartbeat_at).total_seconds()
    return age >= STALE_AFTER_S
