"""What a worker is given and what it gives back: one lifetime, as pure data.

A :class:`LifetimeTask` says everything a lifetime needs — the body, where learning starts, the
learning and episode settings, and the seed of its random stream — and nothing about where it
runs. A :class:`LifetimeResult` is what the driver commits to the store. Both are frozen and
picklable, so any back end (inline, a process pool, a cluster) can carry them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from lamarckctl.config import EpisodeSettings, LearningSettings
from lamarckctl.evolve.selection import Key
from lamarckctl.learn.state import CmaState
from lamarckctl.store.encoding import PackedChain, StateRow

__all__ = ["Encoding", "LifetimeTask", "LifetimeResult", "ProgressEvent", "TaskId"]

#: Identifies a task across runs sharing the workers: (run id, individual key).
TaskId = tuple[int, Key]


@dataclass(frozen=True, eq=False)
class Encoding:
    """How a worker encodes the final state for the store, so the driver only writes bytes.

    Attributes:
        codec: the experiment's ``store.codec``.
        start_chain: the start covariance in the factored form the store rebuilds it in (the
            final may be stored relative to it); None when the start C is the identity.
    """

    codec: str
    start_chain: PackedChain | None = None


@dataclass(frozen=True, eq=False)
class LifetimeTask:
    """One individual's lifetime: learn a controller for a body and report how well it walks.

    Attributes:
        run_id: the run the individual belongs to (for routing the result back).
        key: the individual's (birth generation, slot) in its run.
        body_json: the body's canonical JSON.
        start_state: where CMA-ES starts (an inherited distribution), or None for the default
            start of SPEC §5 (mean 0 or a random mean per ``learning.start_mean``, sigma0, C = I).
        learning: budget, population, sigma0, engine, eigendecomposition mode, start mean.
        episode: the episode settings.
        root_seed: the run's seed; the lifetime draws from ``(seed, generation, slot, LEARNING)``
            and a random start mean from ``(seed, generation, slot, START_MEAN)``.
        encoding: when given, the result carries the final state encoded for the store
            (``final_row``) and neither state dense: the driver built the start and keeps its
            row. None: the result carries both states dense.
        arithmetic: the fingerprint key the run's lifetimes are computed with; a worker whose
            own differs refuses the task before learning (a ``refused`` result). None: any
            arithmetic is accepted (``lamarckctl learn``, or a mix the user allowed).
        first_candidate: the first controller to evaluate, when it is not the start mean
            (``learning.first_candidate = "lineage"``, SPEC §12.1); None = the start mean.
    """

    run_id: int
    key: Key
    body_json: str
    start_state: CmaState | None
    learning: LearningSettings
    episode: EpisodeSettings
    root_seed: int
    encoding: Encoding | None = None
    arithmetic: str | None = None
    first_candidate: np.ndarray | None = None

    @property
    def task_id(self) -> TaskId:
        return (self.run_id, self.key)


@dataclass(frozen=True, eq=False)
class LifetimeResult:
    """The outcome of one lifetime.

    Attributes:
        run_id, key: which individual (copied from the task).
        status: ``ok``, or ``failed`` when the simulation or learning broke (NaN state, compile
            error, every episode failed); then ``reason`` says why and the numbers may be None.
            ``refused``: the worker's arithmetic is not the run's; nothing was learned.
        reason: why it failed or was refused, one line; None when ok.
        initial_fitness: fitness of the first candidate (SPEC §5; the start mean by default).
        fitness: locomotion fitness, the best episode fitness reached.
        best_params: the parameters (n,) that reached ``fitness``.
        start_state: the distribution learning started from (its generator state included);
            None when the task asked for an encoded result.
        final_state: the distribution after the last CMA generation; None likewise.
        final_row: the final state encoded for the store, when the task gave an ``encoding``.
        curve_best, curve_mean: best and mean fitness per CMA generation (G,).
        contacts: hinge–floor contact onsets of the best episode.
        height_penalty: the height penalty of the best episode (metres).
        n_evals: episodes evaluated within the budget.
        n_failed: of those, how many failed (NaN).
        wall_s: wall-clock seconds of the whole lifetime.
        cma_s: seconds spent in CMA-ES (ask + tell).
        fingerprint: the key of the arithmetic the worker computed with.
        fingerprint_payload: that fingerprint whole (for the store's ``fingerprint`` table).
        host: the machine the worker ran on.
    """

    run_id: int
    key: Key
    status: Literal["ok", "failed", "refused"]
    reason: str | None = None
    initial_fitness: float | None = None
    fitness: float | None = None
    best_params: np.ndarray | None = None
    start_state: CmaState | None = None
    final_state: CmaState | None = None
    final_row: StateRow | None = None
    curve_best: np.ndarray = field(default_factory=lambda: np.zeros(0))
    curve_mean: np.ndarray = field(default_factory=lambda: np.zeros(0))
    contacts: int | None = None
    height_penalty: float | None = None
    n_evals: int = 0
    n_failed: int = 0
    wall_s: float = 0.0
    cma_s: float | None = None
    fingerprint: str | None = None
    fingerprint_payload: dict[str, Any] | None = None
    host: str | None = None

    def __post_init__(self) -> None:
        if self.status == "ok" and (self.fitness is None or not math.isfinite(self.fitness)):
            raise ValueError(f"an ok lifetime needs a finite fitness, got {self.fitness!r}")
        if self.status in ("failed", "refused") and not self.reason:
            raise ValueError(f"a {self.status} lifetime needs a reason")

    @property
    def task_id(self) -> TaskId:
        return (self.run_id, self.key)

    @property
    def ok(self) -> bool:
        return self.status == "ok"


@dataclass(frozen=True)
class ProgressEvent:
    """A lifetime finished one CMA generation (for progress display only).

    Attributes:
        run_id, key: which individual.
        generation: the CMA generation just finished (1..total).
        total: CMA generations of the lifetime.
        best: best fitness of that generation.
    """

    run_id: int
    key: Key
    generation: int
    total: int
    best: float
