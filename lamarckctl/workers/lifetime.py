"""One lifetime: build the episode runner for a body and learn its controller (SPEC §4–5).

:func:`run_lifetime` is the only place that builds an
:class:`~lamarckctl.sim.episode.EpisodeRunner` and calls :func:`~lamarckctl.learn.loop.learn`.
Every back end runs this same function, so results depend on the task alone. A failure of the
simulation or the learner becomes a ``failed`` result with its reason, never an exception: the
run records it and goes on (STYLE: a failed individual is data).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from lamarckctl.learn.state import CmaState
from lamarckctl.workers.tasks import LifetimeResult, LifetimeTask, ProgressEvent

if TYPE_CHECKING:
    from lamarckctl.sim.episode import EpisodeRunner

__all__ = ["run_lifetime", "default_start", "FAULT_ENV"]

#: Test hook: ``"G:S,G:S"`` makes the lifetimes of those (generation, slot) keys fail, in any
#: run, as a simulation failure would. Read by the worker itself so it reaches process workers.
FAULT_ENV = "LAMARCKCTL_TEST_FAIL"


def default_start(task: LifetimeTask, dim: int) -> CmaState:
    """The default start of SPEC §5 for ``task``: mean 0 (or random), sigma0, C = I."""
    from lamarckctl.learn.loop import start_mean
    from lamarckctl.learn.state import default_state
    from lamarckctl.seeding import Purpose, rng_for

    mean = None
    if task.learning.start_mean == "random":
        rng = rng_for(task.root_seed, task.key.generation, task.key.slot, Purpose.START_MEAN)
        mean = start_mean(dim, rng)
    return default_state(dim, task.learning.sigma0, mean=mean)


class _Recorder:
    """Wraps the runner's batch evaluation for :func:`learn`, keeping every batch's details.

    ``learn`` sees only fitness; contacts and height penalty of the best episode are looked up
    afterwards from the batch it came from (call 0 is the start mean, call g generation g).
    """

    def __init__(self, runner: EpisodeRunner) -> None:
        self._runner = runner
        self.batches: list[Any] = []

    def __call__(self, params: np.ndarray) -> np.ndarray:
        batch = self._runner.evaluate(params)
        self.batches.append(batch)
        return np.asarray(batch.fitness, dtype=float)

    def best_details(self, generation: int) -> tuple[int | None, float | None]:
        batch = self.batches[generation]
        fitness = np.asarray(batch.fitness, dtype=float)
        if np.isnan(fitness).all():
            return None, None
        k = int(np.nanargmax(fitness))  # the same pick as learn(): the first best
        height = np.asarray(batch.height_penalty, dtype=float)  # one per body, or per candidate
        return int(np.asarray(batch.contacts)[k]), float(height if height.ndim == 0 else height[k])


def _injected_fault(task: LifetimeTask) -> str | None:
    spec = os.environ.get(FAULT_ENV, "")
    wanted = {item.strip() for item in spec.split(",") if item.strip()}
    if f"{task.key.generation}:{task.key.slot}" in wanted:
        return f"injected failure ({FAULT_ENV})"
    return None


def run_lifetime(
    task: LifetimeTask,
    on_progress: Callable[[ProgressEvent], None] | None = None,
    clock: Callable[[], float] = time.perf_counter,
) -> LifetimeResult:
    """Learn the controller of ``task``'s body and evaluate it.

    Args:
        task: the lifetime to run.
        on_progress: called after every CMA generation (for progress display).
        clock: a monotonic clock in seconds, for the wall time.

    Returns:
        An ``ok`` result with finite fitness, or a ``failed`` one with its reason. BLAS runs on
        one thread meanwhile (results must not depend on the caller's thread settings).
    """
    from threadpoolctl import threadpool_limits

    # BLAS with several threads sums in a different order than with one: hold it to one
    # thread here, wherever the lifetime runs, so results never depend on the caller.
    with threadpool_limits(limits=1):
        return _run_lifetime(task, on_progress, clock)


def _run_lifetime(
    task: LifetimeTask,
    on_progress: Callable[[ProgressEvent], None] | None,
    clock: Callable[[], float],
) -> LifetimeResult:
    t0 = clock()

    def failed(reason: str) -> LifetimeResult:
        one_line = " ".join(reason.split())[:500]
        return LifetimeResult(task.run_id, task.key, "failed", one_line, wall_s=clock() - t0)

    try:
        from lamarckctl.body.tree import Body
        from lamarckctl.brain.layout import BrainLayout
        from lamarckctl.learn.loop import learn, n_generations
        from lamarckctl.seeding import Purpose, rng_for
        from lamarckctl.sim.episode import EpisodeRunner

        fault = _injected_fault(task)
        if fault:
            return failed(fault)
        body = Body.from_json(task.body_json)
        dim = BrainLayout(body.n_hinges, task.episode.joint_velocity_inputs).n_params
        start = task.start_state if task.start_state is not None else default_start(task, dim)
        if start.dim != dim:
            return failed(f"start state has dimension {start.dim}, the controller has {dim}")
        runner = EpisodeRunner(body, task.episode, n_threads=1)
        recorder = _Recorder(runner)
        total = n_generations(task.learning.budget, task.learning.popsize)

        def on_generation(gen: int, best: float, _mean: float) -> None:
            if on_progress is not None:
                on_progress(ProgressEvent(task.run_id, task.key, gen, total, best))

        rng = rng_for(task.root_seed, task.key.generation, task.key.slot, Purpose.LEARNING)
        res = learn(
            recorder,
            start,
            rng=rng,
            budget=task.learning.budget,
            popsize=task.learning.popsize,
            engine=task.learning.engine,
            eig_mode=task.learning.eig,
            on_generation=on_generation,
            clock=clock,
        )
    except Exception as exc:  # noqa: BLE001 - any failure of one lifetime is data, not a crash
        return failed(f"{type(exc).__name__}: {exc}")

    if not math.isfinite(res.fitness):
        return failed(f"every episode failed (fitness {res.fitness}, {res.n_failed} NaN)")
    contacts, height = recorder.best_details(res.best_generation)
    return LifetimeResult(
        run_id=task.run_id,
        key=task.key,
        status="ok",
        initial_fitness=None if math.isnan(res.initial_fitness) else res.initial_fitness,
        fitness=res.fitness,
        best_params=res.best_params,
        start_state=res.start_state,
        final_state=res.final_state,
        curve_best=res.curve_best,
        curve_mean=res.curve_mean,
        contacts=contacts,
        height_penalty=height,
        n_evals=res.n_evals,
        n_failed=res.n_failed,
        wall_s=clock() - t0,
        cma_s=res.cma_time_s,
    )
