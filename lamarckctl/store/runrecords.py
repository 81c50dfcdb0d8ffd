"""The records of experiments and runs, and their enumerations: what a glance at a store needs.

They are part of :mod:`lamarckctl.store.records` (which re-exports them), kept apart because they
need neither numpy nor SQLAlchemy: ``inspect runs`` reads a store with :mod:`.glance` and Python's
sqlite3 alone, and starts in a fraction of a second.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from enum import StrEnum
from typing import Any

from lamarckctl.bounds import MAX_INTEGER
from lamarckctl.conditions import Condition
from lamarckctl.errors import ConfigError, NotFoundError

__all__ = [
    "IMPORTED",
    "VERSION_KEYS",
    "Inheritance",
    "RunStatus",
    "ExperimentRecord",
    "RunRecord",
    "GenerationStats",
    "RunActivity",
    "run_status",
    "run_not_found",
    "find_by_key",
]

#: The package versions an experiment records, one column each.
VERSION_KEYS: tuple[str, ...] = ("lamarckctl", "mujoco", "cmaes", "numpy", "python")


class Inheritance(StrEnum):
    """How an offspring's controller search starts (SPEC §6; the modes: docs/inheritance.md).

    The same values, in the same order, as :data:`lamarckctl.conditions.INHERITANCES`.
    """

    DARWIN = "darwin"
    LAMARCK = "lamarck"
    LAMARCK_MEAN = "lamarck-mean"
    LAMARCK_BEST = "lamarck-best"
    LAMARCK_GATED = "lamarck-gated"
    LAMARCK_SCALED = "lamarck-scaled"


#: How an imported run's ``message`` begins (``db import``): analysis only, so ``run extend``
#: refuses it.
IMPORTED = "imported from an export"


class RunStatus(StrEnum):
    """The life of a run: created → running → done, or interrupted/failed (resumable)."""

    CREATED = "created"
    RUNNING = "running"
    INTERRUPTED = "interrupted"
    DONE = "done"
    FAILED = "failed"


@dataclass(frozen=True)
class ExperimentRecord:
    """An experiment: a named, resolved config and the software versions that ran it.

    Attributes:
        id: primary key.
        name: unique name.
        config: the resolved config as a JSON object.
        created_at: UTC creation time.
        versions: ``{key: version}`` for :data:`VERSION_KEYS` (missing keys are None).
        note: the researcher's note on it (None: none).
        tags: its tags, sorted.
    """

    id: int
    name: str
    config: dict[str, Any]
    created_at: datetime
    versions: dict[str, str | None]
    note: str | None = None
    tags: tuple[str, ...] = ()


@dataclass(frozen=True)
class RunRecord:
    """One run: a condition (inheritance × novelty) of an experiment with one root seed.

    Attributes:
        id: primary key.
        experiment_id: the experiment it belongs to.
        inheritance: darwin, lamarck or a mode beyond the paper (e.g. lamarck-gated).
        novelty: whether selection uses combined (locomotion × novelty) fitness.
        seed: the root seed (SPEC §11).
        status: see :class:`RunStatus`.
        current_generation: the last generation committed, None before P_0 is committed.
        created_at, started_at, finished_at: UTC times (None until they happen).
        driver_host, driver_pid, heartbeat_at: the driver that holds (or last held) the run.
        message: why the run failed or was interrupted, if it did.
        note: the researcher's note on it (None: none).
        tags: its tags, sorted.
        generations: the generations it is planned for when it was extended past its
            experiment's ``evolution.generations``; None: the experiment's.
    """

    id: int
    experiment_id: int
    inheritance: Inheritance
    novelty: bool
    seed: int
    status: RunStatus
    current_generation: int | None
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None
    driver_host: str | None
    driver_pid: int | None
    heartbeat_at: datetime | None
    message: str | None
    note: str | None = None
    tags: tuple[str, ...] = ()
    generations: int | None = None

    @property
    def condition(self) -> Condition:
        """The run's condition (its ``label`` is the CLI spelling, e.g. ``lamarck,novelty``)."""
        return Condition(self.inheritance.value, self.novelty)

    def planned_generations(self, experiment_generations: int) -> int:
        """The generations the run is planned for: its own when extended, else its
        experiment's (``evolution.generations``, given)."""
        return experiment_generations if self.generations is None else self.generations


@dataclass(frozen=True)
class GenerationStats:
    """One row of the ``generation_stats`` view (SPEC §9).

    Attributes:
        run_id, generation: which P_g.
        size: members of P_g.
        mean_fitness, max_fitness: locomotion fitness over P_g.
        mean_parent_distance: mean donor–child descriptor distance over the offspring born in
            generation g (None for generation 0).
    """

    run_id: int
    generation: int
    size: int
    mean_fitness: float | None
    max_fitness: float | None
    mean_parent_distance: float | None


@dataclass(frozen=True)
class RunActivity:
    """What a run's drivers have committed so far, for watching it from outside.

    Attributes:
        per_generation: individuals committed, by birth generation.
        learned: how many of them ran a lifetime (viable bodies; failures included).
        recent: commit times (UTC) of the latest lifetimes, oldest first.
        mean_wall_s: mean wall time of a lifetime on its worker, None before the first.
    """

    per_generation: dict[int, int]
    learned: int
    recent: tuple[datetime, ...]
    mean_wall_s: float | None


def run_status(value: RunStatus | str) -> RunStatus:
    """``value`` as a :class:`RunStatus`; an unknown one is a ConfigError naming the choices."""
    try:
        return RunStatus(value)
    except ValueError:
        names = ", ".join(s.value for s in RunStatus)
        raise ConfigError(f"run status must be one of {names}, got {value!r}") from None


def run_not_found(run_id: int, label: str) -> NotFoundError:
    """The error for a run id that ``label`` does not hold, saying how to list them."""
    return NotFoundError(
        f"no run with id {run_id} in {label}; `lamarckctl query "
        "'SELECT id, inheritance, novelty, seed, status FROM run'` lists them"
    )


def find_by_key(key: str, get: Callable[[int | str], ExperimentRecord]) -> ExperimentRecord:
    """The experiment a user named with ``key``: ``get(id)`` when it is all digits and some
    experiment has that id, else ``get(name)`` (the rule of ``Store.find_experiment``).

    Raises:
        ConfigError: an empty ``key``.
        NotFoundError: ``get`` found no experiment of that id or name.
    """
    if not key.strip():
        raise ConfigError("experiment: the name or id is empty; give one")
    if key.isascii() and key.isdigit() and len(key) <= len(str(MAX_INTEGER)):
        try:
            return get(int(key))
        except NotFoundError:
            pass
    return get(key)
