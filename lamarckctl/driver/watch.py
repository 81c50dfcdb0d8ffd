"""A run as another terminal sees it: is its driver alive, where is it, when will it finish.

Everything comes from the store, so it works from any machine that can read the store (a login
node watching a batch job, a read-only copy): the run's status and its driver's heartbeat, the
individuals committed per generation, and the commit times of its latest lifetimes. A
``running`` run whose driver is gone (the rule ``resume`` uses, :func:`~.liveness.is_abandoned`)
is shown as ``dead``, not ``running``.

The ETA is :func:`~.pace.eta_s`, the one the progress bars of ``run`` and ``resume`` show.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from typing import TYPE_CHECKING

from lamarckctl.driver.liveness import is_abandoned
from lamarckctl.driver.pace import PACE_OF, eta_s, viable_share
from lamarckctl.store.runrecords import RunRecord, RunStatus

if TYPE_CHECKING:
    from lamarckctl.config import ExperimentConfig
    from lamarckctl.store.api import Store
    from lamarckctl.store.glance import Glance

__all__ = ["RunWatch", "watch_run", "planned_config", "DEAD"]

#: How a ``running`` run whose driver is gone is shown.
DEAD = "dead"


def planned_config(config: ExperimentConfig, run: RunRecord) -> ExperimentConfig:
    """The config ``run`` is driven with: its experiment's, with the run's own generations when
    it was extended (``run.generations``). Nothing else differs, so every generation before the
    extension is planned, drawn and selected exactly as it was (docs/running.md)."""
    if run.generations is None or run.generations == config.evolution.generations:
        return config
    evolution = config.evolution.model_copy(update={"generations": run.generations})
    return config.model_copy(update={"evolution": evolution})


@dataclass(frozen=True)
class RunWatch:
    """Where a run stands.

    Attributes:
        status: the stored status, except ``dead`` for a ``running`` run whose driver is gone.
        heartbeat_age_s: seconds since its driver's last heartbeat (None if it never had one).
        generation: the generation in progress (None once the run is done).
        done: individuals of that generation committed so far.
        size: individuals that generation has in all.
        eta_s: seconds until the run is done at its current pace; None unless it is running
            with a live driver and at least two lifetimes set the pace.
    """

    status: str
    heartbeat_age_s: float | None
    generation: int | None
    done: int
    size: int
    eta_s: float | None


def watch_run(
    store: Store | Glance, run: RunRecord, config: ExperimentConfig, now: datetime | None = None
) -> RunWatch:
    """Read where ``run`` stands from ``store`` (read-only is enough)."""
    now = now or datetime.now(UTC)
    dead = is_abandoned(run, now)
    status = DEAD if dead else run.status.value
    age = None if run.heartbeat_at is None else max(0.0, (now - run.heartbeat_at).total_seconds())
    ev = config.evolution
    generation = 0 if run.current_generation is None else run.current_generation + 1
    if run.status is RunStatus.DONE or generation > ev.generations:
        return RunWatch(status, age, None, 0, 0, None)
    size = ev.mu if generation == 0 else ev.lambda_
    activity = store.run_activity(run.id, recent=PACE_OF)
    done = activity.per_generation.get(generation, 0)
    eta = None
    if run.status is RunStatus.RUNNING and not dead:
        committed = sum(activity.per_generation.values())
        eta = eta_s(
            [t.timestamp() for t in activity.recent],
            config.n_individuals - committed,
            viable_share(committed, activity.learned),
        )
    return RunWatch(status, age, generation, done, size, eta)
