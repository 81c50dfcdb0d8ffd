"""The values that cross the store's boundary: frozen dataclasses, never ORM rows.

Inputs (:class:`NewIndividual`, :class:`NewParentLink`, :class:`PopulationEntry`) are built by the
driver; outputs (``*Record``) are what every read returns. Enumerations are ``str`` enums whose
values are exactly what the SQL columns hold, so a query can compare against them directly.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from enum import StrEnum
from typing import Any

import numpy as np

from lamarckctl.bounds import MAX_INTEGER
from lamarckctl.learn.state import CmaState
from lamarckctl.origins import Origin, Role
from lamarckctl.store.codecs import IDENTITY_CODEC, INHERITED_CODEC
from lamarckctl.store.encoding import StateRow
from lamarckctl.store.readonly import QueryResult
from lamarckctl.store.runrecords import (
    VERSION_KEYS,
    ExperimentRecord,
    GenerationStats,
    Inheritance,
    RunActivity,
    RunRecord,
    RunStatus,
)

#: The longest experiment name, in characters.
MAX_NAME_LENGTH = 100
#: The longest tag of an experiment or a run, in characters.
MAX_TAG_LENGTH = 100
#: The longest note of an experiment or a run, in characters.
MAX_NOTE_LENGTH = 10_000

__all__ = [
    "MAX_INTEGER",
    "MAX_NAME_LENGTH",
    "MAX_TAG_LENGTH",
    "MAX_NOTE_LENGTH",
    "DESCRIPTOR_COLUMNS",
    "VERSION_KEYS",
    "Inheritance",
    "RunStatus",
    "Origin",
    "Role",
    "IndividualStatus",
    "Phase",
    "CovariancePolicy",
    "ExperimentRecord",
    "RunRecord",
    "NewParentLink",
    "ParentLinkRecord",
    "LearningCurve",
    "NewIndividual",
    "IndividualRecord",
    "PopulationEntry",
    "Membership",
    "CmaStorage",
    "ArchiveEntry",
    "GenerationStats",
    "LineageEntry",
    "RunActivity",
    "QueryResult",
    "CmaState",
]

#: The descriptor columns of ``individual``, in descriptor-vector order (SPEC §8).
DESCRIPTOR_COLUMNS: tuple[str, ...] = (
    "branching",
    "limbs",
    "length_of_limbs",
    "coverage",
    "joints",
    "proportion",
    "symmetry",
    "size",
)


class IndividualStatus(StrEnum):
    """The outcome of an individual's lifetime.

    ``ok``: learned and evaluated; ``nonviable``: too few hinges, fitness 0, never simulated;
    ``failed``: simulation or learning broke (the reason is recorded, the run goes on).
    """

    OK = "ok"
    NONVIABLE = "nonviable"
    FAILED = "failed"


class Phase(StrEnum):
    """Which CMA state of an individual: where its learning started, or where it ended."""

    START = "start"
    FINAL = "final"


class CovariancePolicy(StrEnum):
    """Which covariance matrices the store keeps (config key ``covariance``).

    ``all``: every one. ``parents``: drop those of individuals that left the population without
    ever being an inheritance donor. ``none``: drop those of every individual that left the
    population. Members of the current population always keep theirs (they may become donors),
    so no setting changes what a run inherits.
    """

    ALL = "all"
    PARENTS = "parents"
    NONE = "none"


def _floats(values: Any, n: int, what: str) -> tuple[float, ...]:
    if hasattr(values, "as_dict"):  # lamarckctl.body.descriptors.Descriptors
        # By name, not by position: the columns can never silently swap two descriptors.
        values = values.as_dict()
    if isinstance(values, Mapping):
        missing = [k for k in DESCRIPTOR_COLUMNS if k not in values]
        if missing:
            raise ValueError(f"{what}: missing {', '.join(missing)}")
        values = [values[k] for k in DESCRIPTOR_COLUMNS]
    out = tuple(float(v) for v in np.asarray(values, dtype=float).reshape(-1))
    if len(out) != n:
        raise ValueError(f"{what}: expected {n} values, got {len(out)}")
    return out


@dataclass(frozen=True)
class NewParentLink:
    """One parent of an individual being added.

    Attributes:
        parent_id: the parent individual (same run).
        role: mutation, crossover_a or crossover_b.
        donor: whether this parent is the inheritance donor (SPEC §6; marked in Darwinian runs
            too, so the parent–child similarity is defined for every condition).
        tree_edit_distance: Zhang–Shasha distance parent → child (SPEC §1.6).
        descriptor_distance: Euclidean descriptor distance parent → child (SPEC §8).
    """

    parent_id: int
    role: Role | str
    donor: bool
    tree_edit_distance: int | None = None
    descriptor_distance: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "role", Role(self.role))


@dataclass(frozen=True)
class ParentLinkRecord:
    """A stored parent link (see :class:`NewParentLink`)."""

    child_id: int
    parent_id: int
    role: Role
    donor: bool
    tree_edit_distance: int | None
    descriptor_distance: float | None


@dataclass(frozen=True, eq=False)
class LearningCurve:
    """Best and mean episode fitness per CMA generation, both (n_generations,) float64."""

    best: np.ndarray
    mean: np.ndarray

    def __post_init__(self) -> None:
        best = np.asarray(self.best, dtype=np.float64).reshape(-1)
        mean = np.asarray(self.mean, dtype=np.float64).reshape(-1)
        if best.shape != mean.shape:
            raise ValueError(f"learning curve: best {best.shape} and mean {mean.shape} differ")
        object.__setattr__(self, "best", best)
        object.__setattr__(self, "mean", mean)

    def __len__(self) -> int:
        return int(self.best.shape[0])


@dataclass(frozen=True, eq=False)
class NewIndividual:
    """Everything one finished individual leaves behind, written in one transaction.

    Attributes:
        run_id: the run.
        generation: birth generation (0 for the initial population).
        slot: index within its birth generation (0-based); (run, generation, slot) is unique, so a
            resumed driver can tell which offspring of a generation are already stored.
        origin: init, mutation or crossover.
        genotype: canonical genotype JSON (``Body.to_json()``).
        genotype_hash: its SHA-256 (``Body.hash``).
        n_modules, n_hinges, n_params: module count (core included), hinge count, controller
            parameter count (0 for a non-viable body).
        descriptors: the 8 descriptors, as a sequence in :data:`DESCRIPTOR_COLUMNS` order, a
            mapping by name or a ``Descriptors`` value.
        viable: at least 4 hinges (SPEC §1.2).
        status: ok, nonviable or failed.
        reason: why it failed (None otherwise).
        initial_fitness: fitness of the starting mean, before learning (SPEC §5).
        fitness: locomotion fitness, the best episode fitness reached.
        contacts: hinge–floor contact onsets of the best episode.
        height_penalty: the height penalty l of the best episode.
        wall_s: wall-clock seconds the lifetime took.
        parents: the parent links (empty for the initial population).
        start_state, final_state: CMA state where learning started and ended (None if it never
            ran, e.g. a non-viable body); the store encodes them.
        start_row, final_row: the same, already encoded the way the store would
            (:mod:`lamarckctl.store.encoding`; a worker encodes its final state, the driver the
            start it built); given instead of ``start_state``/``final_state``, they are written
            as they are.
        curve: the learning curve (None if learning never ran).
        best_params: best controller parameters (n_params,) float64 (None if none).
        worker_id: the worker that learned it (:meth:`Store.worker_for`); None if none did.
    """

    run_id: int
    generation: int
    slot: int
    origin: Origin | str
    genotype: str
    genotype_hash: str
    n_modules: int
    n_hinges: int
    n_params: int
    descriptors: Any
    viable: bool
    status: IndividualStatus | str = IndividualStatus.OK
    reason: str | None = None
    initial_fitness: float | None = None
    fitness: float | None = None
    contacts: int | None = None
    height_penalty: float | None = None
    wall_s: float | None = None
    parents: Sequence[NewParentLink] = ()
    start_state: CmaState | None = None
    final_state: CmaState | None = None
    start_row: StateRow | None = None
    final_row: StateRow | None = None
    curve: LearningCurve | None = None
    best_params: np.ndarray | None = None
    worker_id: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", Origin(self.origin))
        object.__setattr__(self, "status", IndividualStatus(self.status))
        object.__setattr__(
            self, "descriptors", _floats(self.descriptors, len(DESCRIPTOR_COLUMNS), "descriptors")
        )
        object.__setattr__(self, "parents", tuple(self.parents))


@dataclass(frozen=True)
class IndividualRecord:
    """A stored individual, without its arrays (read those with the ``Store`` methods).

    Attributes are those of :class:`NewIndividual` (descriptors as a tuple of 8 floats in
    :data:`DESCRIPTOR_COLUMNS` order), plus ``id`` and ``created_at``.
    """

    id: int
    run_id: int
    generation: int
    slot: int
    origin: Origin
    genotype: str
    genotype_hash: str
    n_modules: int
    n_hinges: int
    n_params: int
    descriptors: tuple[float, ...]
    viable: bool
    status: IndividualStatus
    reason: str | None
    initial_fitness: float | None
    fitness: float | None
    contacts: int | None
    height_penalty: float | None
    wall_s: float | None
    created_at: datetime

    def descriptor_dict(self) -> dict[str, float]:
        """``{name: value}`` in :data:`DESCRIPTOR_COLUMNS` order."""
        return dict(zip(DESCRIPTOR_COLUMNS, self.descriptors, strict=True))

    def genotype_dict(self) -> dict[str, Any]:
        """The genotype as a JSON object (``Body.from_dict`` rebuilds the body)."""
        return dict(json.loads(self.genotype))


@dataclass(frozen=True)
class PopulationEntry:
    """Membership of one individual in P_g, with its scores at that generation.

    Attributes:
        individual_id: the member.
        rank: 0 = best by selection fitness.
        novelty: novelty at this generation (None without novelty).
        combined_fitness: locomotion × novelty at this generation (None without novelty).
    """

    individual_id: int
    rank: int
    novelty: float | None = None
    combined_fitness: float | None = None


@dataclass(frozen=True)
class Membership:
    """One generation whose population P_g held an individual, with its scores there.

    Attributes:
        generation: the generation g.
        rank: 0 = best by selection fitness.
        novelty: novelty at this generation (None without novelty).
        combined_fitness: locomotion × novelty at this generation (None without novelty).
    """

    generation: int
    rank: int
    novelty: float | None
    combined_fitness: float | None


@dataclass(frozen=True)
class CmaStorage:
    """How the store keeps one CMA state of an individual (nothing is decoded to say so).

    Attributes:
        phase: where learning started or ended.
        sigma: the step size σ.
        generation: CMA-ES generations run before this state.
        codec: ``cma_state.cov_codec``: ``identity`` or ``inherited`` (C rebuilt, nothing
            stored), ``lowrank-f32`` or a dense codec (docs/store.md).
        stored: whether C's bytes are in the store (False for a rebuilt or a pruned C).
        stored_bytes: the bytes of the stored C (0 when none are).
        error: max |C read back - C| as measured when written (None: not measured).
    """

    phase: Phase
    sigma: float
    generation: int
    codec: str
    stored: bool
    stored_bytes: int
    error: float | None

    @property
    def rebuilt(self) -> bool:
        """C is rebuilt exactly when read (the identity, or the donor's final C mapped)."""
        return self.codec in (IDENTITY_CODEC, INHERITED_CODEC)


@dataclass(frozen=True)
class ArchiveEntry:
    """One entry of a run's novelty archive: the individual and its descriptors."""

    individual_id: int
    generation: int
    descriptors: tuple[float, ...]


@dataclass(frozen=True)
class LineageEntry:
    """An ancestor of an individual at its shortest depth (1 = parent)."""

    ancestor_id: int
    depth: int
