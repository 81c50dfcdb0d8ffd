"""One lifetime: build the episode runner for a body and learn its controller (SPEC §4–5).

:func:`learn_body` is the only place that builds an :class:`~lamarckctl.sim.episode.EpisodeRunner`
for learning and calls :func:`~lamarckctl.learn.loop.learn` (start state, seeds, learning): every
back end runs :func:`run_lifetime` over it, and ``lamarckctl learn`` calls it for one body, so
results depend on the body, settings and seeds alone. A failure of the
simulation or the learner becomes a ``failed`` result with its reason, never an exception: the
run records it and goes on (STYLE: a failed individual is data).
"""

from __future__ import annotations

import dataclasses
import math
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from lamarckctl.evolve.selection import Key
from lamarckctl.learn.state import CmaState
from lamarckctl.workers.tasks import Encoding, LifetimeResult, LifetimeTask, ProgressEvent

if TYPE_CHECKING:
    from lamarckctl.body.tree import Body
    from lamarckctl.config import EpisodeSettings, LearningSettings
    from lamarckctl.learn.loop import LearningResult
    from lamarckctl.sim.episode import EpisodeRunner
    from lamarckctl.sim.warp_engine import WarpEpisodeRunner
    from lamarckctl.store.encoding import StateRow

__all__ = [
    "run_lifetime",
    "default_start",
    "default_start_state",
    "encode_final_state",
    "learn_body",
    "Learned",
    "StartStateError",
]


class StartStateError(ValueError):
    """A start state whose dimension is not the controller's."""


def default_start(task: LifetimeTask, dim: int) -> CmaState:
    """The default start of SPEC §5 for ``task``: mean 0 (or random), sigma0, C = I."""
    return default_start_state(task.learning, task.root_seed, task.key, dim)


def default_start_state(learning: LearningSettings, root_seed: int, key: Key, dim: int) -> CmaState:
    """The default start of SPEC §5 for the individual ``key`` of a run seeded ``root_seed``."""
    from lamarckctl.learn.loop import start_mean
    from lamarckctl.learn.state import default_state
    from lamarckctl.seeding import Purpose, rng_for

    mean = None
    if learning.start_mean == "random":
        rng = rng_for(root_seed, key.generation, key.slot, Purpose.START_MEAN)
        mean = start_mean(dim, rng)
    return default_state(dim, learning.sigma0, mean=mean)


def encode_final_state(encoding: Encoding, start: CmaState, final: CmaState) -> StateRow:
    """The store's row of a lifetime's final state, encoded as the store would encode it.

    The covariance is stored relative to the start's (``encoding.start_chain``, or the
    identity), with the same rules and the same arithmetic as
    :meth:`~lamarckctl.store.api.Store.add_individual` applies to a dense state, so the bytes
    written are the same either way.
    """
    from lamarckctl.store.encoding import FactoredCov, encode_final

    chain = (
        FactoredCov.identity(start.dim)
        if encoding.start_chain is None
        else encoding.start_chain.unpack(start.cov)
    )
    return encode_final(final, chain, encoding.codec)


class _Recorder:
    """Wraps the runner's batch evaluation for :func:`learn`, keeping every batch's details.

    ``learn`` sees only fitness; contacts and height penalty of the best episode are looked up
    afterwards from the batch it came from (call 0 is the first candidate, call g generation g;
    with the first candidate in the budget, call g - 1 is generation g).
    """

    def __init__(self, runner: EpisodeRunner | WarpEpisodeRunner) -> None:
        self._runner = runner
        self.batches: list[Any] = []

    def __call__(self, params: np.ndarray) -> np.ndarray:
        batch = self._runner.evaluate(params)
        self.batches.append(batch)
        return np.asarray(batch.fitness, dtype=float)

    def best_details(
        self, generation: int, in_budget: bool = False
    ) -> tuple[int | None, float | None]:
        """Contacts and height penalty of the best episode of CMA generation ``generation``.

        Generation 0 is the first candidate: its own call, or candidate 0 of generation 1's
        call when it was part of the budget (``in_budget``).
        """
        batch = self.batches[max(0, generation - 1)] if in_budget else self.batches[generation]
        fitness = np.asarray(batch.fitness, dtype=float)
        if in_budget and generation <= 1:
            fitness = fitness.copy()
            if generation == 0:
                fitness[1:] = np.nan  # the first candidate is row 0
            else:
                fitness[0] = np.nan  # the best was sampled, not the first candidate
        if np.isnan(fitness).all():
            return None, None
        k = int(np.nanargmax(fitness))  # the same pick as learn(): the first best
        height = np.asarray(batch.height_penalty, dtype=float)  # one per body, or per candidate
        return int(np.asarray(batch.contacts)[k]), float(height if height.ndim == 0 else height[k])


@dataclass(frozen=True)
class Learned:
    """What :func:`learn_body` gives back: the learning result and the episodes behind it."""

    result: LearningResult
    n_params: int
    recorder: _Recorder


def learn_body(
    body: Body,
    learning: LearningSettings,
    episode: EpisodeSettings,
    root_seed: int,
    key: Key = Key(0, 0),
    start: CmaState | None = None,
    *,
    first: np.ndarray | None = None,
    n_threads: int = 1,
    on_generation: Callable[[int, float, float], None] | None = None,
    clock: Callable[[], float] = time.perf_counter,
) -> Learned:
    """One lifetime of learning of ``body`` (SPEC §4–5): the start state, the seeds, CMA-ES.

    Args:
        body: the body.
        learning: budget, population, engine, sigma0 and start mean of a default start.
        episode: the episode settings.
        root_seed: the run's root seed; the streams are (root_seed, key, learning) and, for a
            random start mean, (root_seed, key, start_mean) (SPEC §11).
        key: the individual's (generation, slot); ``lamarckctl learn`` uses (0, 0).
        start: an inherited start state; None = the default start of SPEC §5.
        first: the first candidate (``learning.first_candidate = "lineage"``); None = the
            start mean.
        n_threads: threads simulating the candidates of a generation.
        on_generation: called after every CMA-ES generation with (generation, best, mean).
        clock: a monotonic clock in seconds.

    Raises:
        StartStateError: ``start`` has another dimension than the controller.
    """
    from threadpoolctl import threadpool_limits

    from lamarckctl.brain.layout import BrainLayout
    from lamarckctl.learn.loop import learn
    from lamarckctl.seeding import Purpose, rng_for
    from lamarckctl.sim.physics import make_runner

    dim = BrainLayout(body.n_hinges, episode.joint_velocity_inputs).n_params
    start = start if start is not None else default_start_state(learning, root_seed, key, dim)
    if start.dim != dim:
        raise StartStateError(f"start state has dimension {start.dim}, the controller has {dim}")
    popsize = learning.popsize_for(dim)
    # A warp batch is one CMA-ES generation: the population is its number of worlds.
    runner = make_runner(body, episode, n_threads=n_threads, n_worlds=popsize)
    recorder = _Recorder(runner)
    rng = rng_for(root_seed, key.generation, key.slot, Purpose.LEARNING)
    # BLAS with several threads sums in a different order than with one: one thread here,
    # whoever calls, so a lifetime never depends on the caller's thread settings.
    with threadpool_limits(limits=1):
        res = learn(
            recorder,
            start,
            rng=rng,
            budget=learning.budget,
            popsize=popsize,
            engine=learning.engine,
            eig_mode=learning.eig,
            on_generation=on_generation,
            clock=clock,
            first=first,
            first_in_budget=learning.first_in_budget,
        )
    return Learned(res, dim, recorder)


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
        An ``ok`` result with finite fitness, or a ``failed`` one with its reason, each with the
        worker's fingerprint and host; a ``refused`` one, learning nothing, when the task names
        another arithmetic than this process's. BLAS runs on one thread meanwhile (results must
        not depend on the caller's thread settings).
    """
    from threadpoolctl import threadpool_limits

    from lamarckctl.arithmetic import current

    host = socket.gethostname()
    try:
        fp = current(task.episode.physics)
    except ImportError as exc:  # a worker without the gpu extra cannot run a warp lifetime
        from lamarckctl.sim.physics import GPU_EXTRA

        return LifetimeResult(
            task.run_id,
            task.key,
            "refused",
            f"a worker on {host} cannot run the warp engine ({exc}): {GPU_EXTRA}",
            host=host,
        )
    if task.arithmetic is not None and fp.key != task.arithmetic:
        return LifetimeResult(
            task.run_id,
            task.key,
            "refused",
            f"a worker on {host} computes with arithmetic {fp.summary}, but run {task.run_id}'s "
            f"lifetimes are computed with {task.arithmetic}: its results would not reproduce; "
            "run the workers on machines of the run's fingerprint (`lamarckctl fingerprint`), "
            "or resume with --allow-mixed-arithmetic to let it in and record the mix",
            fingerprint=fp.key,
            fingerprint_payload=fp.payload,
            host=host,
        )
    # BLAS with several threads sums in a different order than with one: hold it to one
    # thread here, wherever the lifetime runs, so results never depend on the caller.
    with threadpool_limits(limits=1):
        result = _run_lifetime(task, on_progress, clock)
    return dataclasses.replace(
        result, fingerprint=fp.key, fingerprint_payload=fp.payload, host=host
    )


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
        from lamarckctl.learn.loop import n_generations

        body = Body.from_json(task.body_json)
        dim = BrainLayout(body.n_hinges, task.episode.joint_velocity_inputs).n_params
        total = n_generations(task.learning.budget, task.learning.popsize_for(dim))

        def on_generation(gen: int, best: float, _mean: float) -> None:
            if on_progress is not None:
                on_progress(ProgressEvent(task.run_id, task.key, gen, total, best))

        learned = learn_body(
            body,
            task.learning,
            task.episode,
            task.root_seed,
            task.key,
            task.start_state,
            first=task.first_candidate,
            on_generation=on_generation,
            clock=clock,
        )
    except StartStateError as exc:
        return failed(str(exc))
    except Exception as exc:  # noqa: BLE001 - any failure of one lifetime is data, not a crash
        return failed(f"{type(exc).__name__}: {exc}")

    res = learned.result
    if not math.isfinite(res.fitness):
        return failed(f"every episode failed (fitness {res.fitness}, {res.n_failed} NaN)")
    in_budget = task.learning.first_in_budget and res.generations > 0
    contacts, height = learned.recorder.best_details(res.best_generation, in_budget)
    start_state: CmaState | None = res.start_state
    final_state: CmaState | None = res.final_state
    final_row = None
    if task.encoding is not None:
        final_row = encode_final_state(task.encoding, res.start_state, res.final_state)
        start_state = final_state = None
    return LifetimeResult(
        run_id=task.run_id,
        key=task.key,
        status="ok",
        initial_fitness=None if math.isnan(res.initial_fitness) else res.initial_fitness,
        fitness=res.fitness,
        best_params=res.best_params,
        start_state=start_state,
        final_state=final_state,
        final_row=final_row,
        curve_best=res.curve_best,
        curve_mean=res.curve_mean,
        contacts=contacts,
        height_penalty=height,
        n_evals=res.n_evals,
        n_failed=res.n_failed,
        wall_s=clock() - t0,
        cma_s=res.cma_time_s,
    )
