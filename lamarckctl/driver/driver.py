"""The driver: several runs sharing one set of workers, with heartbeats and clean interrupts.

The driver is the only code that talks to both the store and the workers (STYLE). It claims
every run it drives (a second driver on the same run is refused), keeps the workers busy with
lifetimes from all its runs — a run waiting at its generation boundary does not idle the
workers while other runs have work — commits each result as it arrives, and sends a heartbeat.
Ctrl-C or SIGTERM stops it cleanly: lifetimes in flight are lost, everything committed stays, and
every run it held is left ``interrupted`` for ``lamarckctl resume`` (a second signal stops it at
once; see :mod:`lamarckctl.driver.interrupts`).
"""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from functools import partial
from typing import Any, TypeVar

from lamarckctl.config import ExperimentConfig
from lamarckctl.driver.interrupts import Interrupts, Stopped, signal_name
from lamarckctl.driver.liveness import HEARTBEAT_S, STALE_AFTER_S, holder_is_gone
from lamarckctl.driver.progress import NullProgress, Progress
from lamarckctl.driver.run_loop import RunLoop
from lamarckctl.driver.watch import planned_config
from lamarckctl.errors import ArithmeticMismatchError, LamarckError, RunStateError
from lamarckctl.store.api import Store
from lamarckctl.store.records import RunRecord
from lamarckctl.workers.base import Workers
from lamarckctl.workers.tasks import LifetimeResult

__all__ = [
    "Driver",
    "RunOutcome",
    "holder_is_gone",
    "planned_config",
    "HEARTBEAT_S",
    "STALE_AFTER_S",
]

T = TypeVar("T")


@dataclass(frozen=True)
class RunOutcome:
    """How a run left the driver.

    Attributes:
        run_id: the run.
        status: ``done``, ``interrupted``, ``failed`` or ``skipped`` (held by another driver).
        message: why, when it is not done.
    """

    run_id: int
    status: str
    message: str | None = None


class Driver:
    """Runs a set of runs to the end (or until interrupted) on the given workers.

    Args:
        store: the open store (writable).
        workers: where lifetimes run.
        progress: receives progress events (the CLI draws them).
        clock: a monotonic clock in seconds (heartbeat timing).
        interrupts: stop signals already being handled by the caller (who installed them
            around starting and closing the workers too); None = installed for :meth:`run`.
        allow_mixed_arithmetic: continue runs computed with another arithmetic than this
            machine's, and accept workers of any arithmetic; the store records the mix. False:
            refuse both (:class:`~lamarckctl.errors.ArithmeticMismatchError`).
    """

    def __init__(
        self,
        store: Store,
        workers: Workers,
        progress: Progress | None = None,
        clock: Callable[[], float] = time.monotonic,
        interrupts: Interrupts | None = None,
        allow_mixed_arithmetic: bool = False,
    ) -> None:
        self.store = store
        self.allow_mixed_arithmetic = allow_mixed_arithmetic
        self.workers = workers
        self.progress = progress or NullProgress()
        self._clock = clock
        self._interrupts = interrupts
        self._host = socket.gethostname()
        self._pid = os.getpid()

    def _config(self, run: RunRecord, cache: dict[int, ExperimentConfig]) -> ExperimentConfig:
        from lamarckctl.driver.setup import runnable_config

        if run.experiment_id not in cache:
            cache[run.experiment_id] = runnable_config(self.store.get_experiment(run.experiment_id))
        return planned_config(cache[run.experiment_id], run)

    def _physics(self, run_id: int, cache: dict[int, ExperimentConfig]) -> str:
        """The physics engine of a run's episodes; refused when this installation lacks it."""
        from lamarckctl.sim.physics import require_physics

        physics = self._config(self.store.get_run(run_id), cache).episode.physics
        require_physics(physics)
        return physics

    def _claim(self, run_id: int) -> RunRecord:
        run = self.store.get_run(run_id)
        stale = 0.0 if holder_is_gone(run, self._host) else STALE_AFTER_S
        return self.store.claim_run(run_id, self._host, self._pid, stale_after_s=stale)

    def run(self, run_ids: Sequence[int]) -> list[RunOutcome]:
        """Drive the runs until each is done, failed, or the driver is interrupted.

        A run another live driver holds is skipped (with a message) when several runs are
        asked for, and refused with :class:`RunStateError` when it is the only one.

        Returns:
            One outcome per run, in the order given.

        Raises:
            KeyboardInterrupt: Ctrl-C or SIGTERM (:class:`~lamarckctl.driver.interrupts.Stopped`,
                with the signal); every held run was released as ``interrupted``.
            LamarckError: the workers broke down; held runs were released as ``interrupted``.
        """
        outcomes: dict[int, RunOutcome] = {}
        configs: dict[int, ExperimentConfig] = {}
        loops: list[RunLoop] = []
        signals: AbstractContextManager[Interrupts] = (
            Interrupts() if self._interrupts is None else nullcontext(self._interrupts)
        )
        from lamarckctl.arithmetic import current

        # A run's arithmetic includes its physics engine (episode.physics): the C engine's or
        # the warp engine's fingerprint, never one for the other.
        engines = {run_id: self._physics(run_id, configs) for run_id in run_ids}
        for run_id in run_ids:  # before anything is claimed: a refusal changes nothing
            here = current(engines[run_id])
            self._check_arithmetic(run_id, here.key, here.summary)
        with signals as intr:
            try:
                for run_id in run_ids:
                    try:
                        run = self._claim(run_id)
                    except RunStateError as exc:
                        if len(run_ids) == 1:
                            raise
                        outcomes[run_id] = RunOutcome(run_id, "skipped", str(exc))
                        self.progress.message(f"skipping run {run_id}: {exc}")
                        continue
                    loop = RunLoop(
                        self.store, run, self._config(run, configs), self.progress, intr.critical
                    )
                    here = current(engines[run_id])
                    self._arithmetic(loop, here.key, here.summary, here.payload)
                    loops.append(loop)
                for loop in loops:
                    self._guarded(loop, loop.begin, outcomes)
                self._drive(loops, outcomes, intr.check)
            except BaseException as exc:
                reason = _reason(exc)
                for loop in loops:
                    if loop.run_id not in outcomes:
                        outcomes[loop.run_id] = self._release(loop, "interrupted", reason)
                raise
        return [outcomes[r] for r in run_ids if r in outcomes]

    def _check_arithmetic(self, run_id: int, key: str, summary: str) -> None:
        """Refuse a run computed with another arithmetic, unless a mix is allowed."""
        have = self.store.run_arithmetic(run_id)
        if have.fingerprint is None or have.fingerprint == key or self.allow_mixed_arithmetic:
            return
        raise ArithmeticMismatchError(
            f"run {run_id} was computed with arithmetic {have.summary or have.fingerprint}, "
            f"but this machine's is {summary}: its next lifetimes would not reproduce the run's; "
            f"continue it where `lamarckctl fingerprint` shows {have.fingerprint}, or pass "
            "--allow-mixed-arithmetic to continue here anyway (the store records the mix)"
        )

    def _arithmetic(self, loop: RunLoop, key: str, summary: str, payload: dict[str, Any]) -> None:
        """Record this driver session's arithmetic on a run it holds; set what workers need."""
        have = self.store.run_arithmetic(loop.run_id)
        mixed = have.fingerprint is not None and have.fingerprint != key
        if (
            have.fingerprint is None
            and loop.store.last_complete_generation(loop.run_id) is not None
        ):
            self.progress.message(
                f"run {loop.run_id} has no arithmetic on record (stored before it was kept); "
                f"it takes this machine's, {key}"
            )
        rec = self.store.record_driver_arithmetic(
            loop.run_id, key, summary, payload, self._host, mixed=mixed
        )
        loop.run_fingerprint = rec.fingerprint
        loop.arithmetic = None if self.allow_mixed_arithmetic else rec.fingerprint
        if mixed:
            self.progress.message(
                f"run {loop.run_id}: continuing with arithmetic {key} although its lifetimes "
                f"were computed with {have.fingerprint}; the store records the mix"
            )

    def _guarded(
        self, loop: RunLoop, step: Callable[[], T], outcomes: dict[int, RunOutcome]
    ) -> T | None:
        """Run one step of a run; a failure of that run ends it (``failed``), not the driver."""
        if loop.run_id in outcomes:
            return None
        try:
            value = step()
        except (KeyboardInterrupt, SystemExit):
            raise
        except Exception as exc:  # noqa: BLE001 - one run's error must not stop the others
            message = str(exc) if isinstance(exc, LamarckError) else f"{type(exc).__name__}: {exc}"
            outcomes[loop.run_id] = self._release(loop, "failed", message)
            return None
        if loop.finished:
            outcomes[loop.run_id] = self._release(loop, "done", None)
        return value

    def _release(self, loop: RunLoop, status: str, message: str | None) -> RunOutcome:
        try:
            self.store.release_run(loop.run_id, status, message)
        except RunStateError as exc:  # another driver took the run over: it is theirs now
            message = str(exc)
        self.progress.run_finished(loop.run_id, status, message)
        return RunOutcome(loop.run_id, status, message)

    def _drive(
        self,
        loops: list[RunLoop],
        outcomes: dict[int, RunOutcome],
        check_stop: Callable[[], None],
    ) -> None:
        in_flight: dict[Future[LifetimeResult], RunLoop] = {}
        last_beat = self._clock()
        turn = 0
        while True:
            check_stop()  # a stop a finalizer swallowed is raised here (see driver.interrupts)
            active = [lp for lp in loops if lp.run_id not in outcomes]
            if not active:
                return
            # A few queued beyond the workers' capacity, so a worker never waits for the driver.
            # Read every round: a cluster's capacity grows as its workers join.
            capacity = self.workers.capacity
            target = capacity + max(1, capacity // 2)
            # Fill the workers round-robin across runs.
            while len(in_flight) < target:
                ready = [lp for lp in active if lp.has_pending and lp.run_id not in outcomes]
                if not ready:
                    break
                loop = ready[turn % len(ready)]
                turn += 1
                task = self._guarded(loop, loop.next_task, outcomes)
                if task is not None:
                    in_flight[self.workers.submit(task)] = loop
                    self.progress.individual_submitted(
                        loop.run_id, task.key.generation, task.key.slot
                    )
            if not in_flight:
                stuck = [lp for lp in active if lp.run_id not in outcomes]
                for lp in stuck:  # nothing to run and not finished: a bug, never silent
                    outcomes[lp.run_id] = self._release(
                        lp, "failed", "internal error: the run has nothing to do but is not done"
                    )
                return
            for future in self.workers.completed(list(in_flight), timeout=1.0):
                loop = in_flight.pop(future)
                try:
                    result = future.result()
                except Exception as exc:  # the back end lost the task (a worker process died)
                    raise LamarckError(
                        f"a worker failed ({type(exc).__name__}: {exc}); "
                        "the runs are resumable with `lamarckctl resume`"
                    ) from exc
                if result.status == "refused":  # a worker of another arithmetic: stop, lose nothing
                    raise ArithmeticMismatchError(str(result.reason))
                if loop.arithmetic is not None and result.fingerprint != loop.arithmetic:
                    # A worker that did not check (an older lamarckctl) is not let in silently.
                    theirs = result.fingerprint or "not on record"
                    raise ArithmeticMismatchError(
                        f"a worker on {result.host or 'an unknown host'} returned a lifetime of "
                        f"run {loop.run_id} computed with arithmetic {theirs}, but the run's is "
                        f"{loop.arithmetic}; run workers of the run's fingerprint (the same "
                        "lamarckctl), or resume with --allow-mixed-arithmetic to let them in "
                        "and record the mix"
                    )
                self._guarded(loop, partial(loop.accept, result), outcomes)
            self.progress.tick()
            now = self._clock()
            if now - last_beat >= HEARTBEAT_S:
                last_beat = now
                for lp in loops:
                    if lp.run_id not in outcomes:
                        self._guarded(lp, partial(self.store.heartbeat, lp.run_id), outcomes)


def _reason(exc: BaseException) -> str:
    """Why the driver stopped, as a released run's message says it."""
    if isinstance(exc, Stopped):
        return f"stopped by {signal_name(exc.signum)}"
    if isinstance(exc, KeyboardInterrupt):
        return "stopped by Ctrl-C"
    return str(exc)
