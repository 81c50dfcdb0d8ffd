"""How long a run has left: the one ETA every command shows.

``inspect runs`` (from the store, in any terminal) and the progress bars of ``run`` and
``resume`` (from the driver's own events) compute it with :func:`eta_s` from the same inputs:
the commit times of the run's latest lifetimes and how many individuals are committed and left.
The run is taken to keep the pace of its latest lifetimes: the median gap between their
commits (which already reflects how many workers the run has, and what it shares them with),
times the lifetimes left. A lifetime is needed only for a viable body (a non-viable one is
committed at once); the viable share of what is left is taken to be the share so far.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence

__all__ = ["eta_s", "viable_share", "PACE_OF"]

#: Lifetimes whose commit times set the pace.
PACE_OF = 30


def eta_s(commit_times_s: Sequence[float], left: int, viable_share: float = 1.0) -> float | None:
    """Seconds until a run is done at the pace of its latest lifetimes.

    Args:
        commit_times_s: commit times (seconds, any origin) of the latest lifetimes, oldest
            first; only the last :data:`PACE_OF` count.
        left: individuals of the run not committed yet.
        viable_share: the share of committed individuals that ran a lifetime (in [0, 1]).

    Returns:
        None until two lifetimes set the pace.
    """
    times = list(commit_times_s)[-PACE_OF:]
    if len(times) < 2:
        return None
    gaps = [b - a for a, b in zip(times, times[1:], strict=False)]
    return max(0, left) * viable_share * max(0.0, statistics.median(gaps))


def viable_share(committed: int, learned: int) -> float:
    """The share of ``committed`` individuals that ran a lifetime (1 before the first)."""
    return learned / committed if committed else 1.0
