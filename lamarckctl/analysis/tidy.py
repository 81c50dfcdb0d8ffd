"""The tidy data every analysis works on: frozen values of numpy arrays, no store in sight.

:func:`lamarckctl.analysis.data.load` builds an :class:`AnalysisData` from a store; tests and
notebooks can build one directly from numbers. Missing values are NaN: a run that has not reached
a generation has NaN in that generation's column.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from lamarckctl.conditions import ALL_CONDITIONS, CONDITIONS, Condition

__all__ = ["RunSummary", "RunSeries", "Offspring", "AnalysisData"]


@dataclass(frozen=True)
class RunSummary:
    """One run as the report lists it.

    Attributes:
        run_id: the store's run id.
        condition: the run's condition.
        seed: the run's root seed.
        status: the run's status in the store (e.g. ``finished``, ``running``).
        generations_done: the last generation whose population is committed (−1: none yet).
        generations_planned: the number of generations the run is configured for.
        analysed: whether the analyses include the run (by default only finished runs).
        best_individual: the run's best individual: viable, learned (status ``ok``), of highest
            locomotion fitness (None: none yet), as ``Store.best_individual`` means it.
        best_fitness: that individual's locomotion fitness.
    """

    run_id: int
    condition: Condition
    seed: int
    status: str
    generations_done: int
    generations_planned: int
    analysed: bool = True
    best_individual: int | None = None
    best_fitness: float | None = None


@dataclass(frozen=True, eq=False)
class RunSeries:
    """Per-generation statistics of the runs of one condition (rows: runs; columns: generations).

    Attributes:
        run_ids: the runs, in row order (r,).
        mean_fitness: mean locomotion fitness of the population P_g (r, G+1).
        max_fitness: max locomotion fitness of P_g (r, G+1).
        mean_distance: mean donor–offspring descriptor distance of the offspring born in
            generation g (r, G+1); NaN in generation 0, which has no parents.
        final_mean_fitness: mean locomotion fitness of each run's last population (r,).
        final_max_fitness: max locomotion fitness of each run's last population (r,).
    """

    run_ids: tuple[int, ...]
    mean_fitness: np.ndarray
    max_fitness: np.ndarray
    mean_distance: np.ndarray
    final_mean_fitness: np.ndarray
    final_max_fitness: np.ndarray

    @property
    def n_runs(self) -> int:
        return len(self.run_ids)

    @classmethod
    def empty(cls, n_generations: int) -> RunSeries:
        """A condition without runs: zero rows, ``n_generations`` columns."""
        blank = np.empty((0, n_generations))
        return cls((), blank, blank, blank, np.empty(0), np.empty(0))


@dataclass(frozen=True, eq=False)
class Offspring:
    """Every analysed offspring: born in generation ≥ 1, viable and learned (one row each).

    Attributes:
        individual_id: store id (n,).
        run_id: the run it belongs to (n,).
        condition: index into :data:`~lamarckctl.conditions.ALL_CONDITIONS` (n,); the
            paper's four come first, so their indices are those of ``CONDITIONS`` too.
        generation: birth generation (n,).
        initial_fitness: fitness of the inherited (or default) controller before learning (n,).
        fitness: locomotion fitness after learning (n,).
        distance: descriptor distance to the donor parent (n,).
    """

    individual_id: np.ndarray
    run_id: np.ndarray
    condition: np.ndarray
    generation: np.ndarray
    initial_fitness: np.ndarray
    fitness: np.ndarray
    distance: np.ndarray

    def __post_init__(self) -> None:
        n = self.individual_id.shape[0]
        for name in ("run_id", "condition", "generation", "initial_fitness", "fitness", "distance"):
            arr = getattr(self, name)
            if arr.shape != (n,):
                raise ValueError(f"Offspring.{name} has shape {arr.shape}, expected ({n},)")

    def __len__(self) -> int:
        return int(self.individual_id.shape[0])

    @classmethod
    def from_rows(cls, rows: list[tuple[int, int, int, int, float, float, float]]) -> Offspring:
        """Build from (id, run, condition index, generation, initial, fitness, distance) rows."""
        cols = list(zip(*rows, strict=True)) if rows else [()] * 7
        ints = [np.asarray(c, dtype=np.int64) for c in cols[:4]]
        floats = [np.asarray(c, dtype=float) for c in cols[4:]]
        return cls(*ints, *floats)

    def where(self, mask: np.ndarray) -> Offspring:
        """The rows where ``mask`` is True."""
        return Offspring(
            self.individual_id[mask],
            self.run_id[mask],
            self.condition[mask],
            self.generation[mask],
            self.initial_fitness[mask],
            self.fitness[mask],
            self.distance[mask],
        )

    def of(self, condition: Condition) -> Offspring:
        """The offspring of one condition."""
        return self.where(self.condition == ALL_CONDITIONS.index(condition))


@dataclass(frozen=True, eq=False)
class AnalysisData:
    """Everything the paper's analyses need from one experiment.

    Attributes:
        experiment: the experiment's name.
        runs: every run of the experiment, analysed or not.
        series: per-generation statistics of the analysed runs, for every condition of
            :data:`~lamarckctl.conditions.ALL_CONDITIONS` (a condition without runs has
            zero rows). Given, it needs the paper's four; the others are filled in empty.
        offspring: the analysed offspring of the analysed runs.
        config: the experiment's resolved config (plain JSON-able data).
        versions: software versions recorded with the experiment (name → version).
        shown: the conditions figures and tables show, in this order; None for the default
            (see :attr:`conditions`).
    """

    experiment: str
    runs: tuple[RunSummary, ...]
    series: Mapping[Condition, RunSeries]
    offspring: Offspring
    config: Mapping[str, object] = field(default_factory=dict)
    versions: Mapping[str, str] = field(default_factory=dict)
    shown: tuple[Condition, ...] | None = None

    def __post_init__(self) -> None:
        missing = [c.label for c in CONDITIONS if c not in self.series]
        if missing:
            raise ValueError(f"AnalysisData.series lacks {', '.join(missing)}")
        widths = {s.mean_fitness.shape[1] for s in self.series.values()}
        if len(widths) != 1:
            raise ValueError(f"every condition needs the same generation columns, got {widths}")
        (width,) = widths
        full = {
            c: self.series[c] if c in self.series else RunSeries.empty(width)
            for c in ALL_CONDITIONS
        }
        object.__setattr__(self, "series", full)  # a frozen value, completed once
        if self.shown is not None and not self.shown:
            raise ValueError("AnalysisData.shown names no condition")

    @property
    def conditions(self) -> tuple[Condition, ...]:
        """The conditions shown: ``shown``, or by default the paper's four (always, as in its
        figures) followed by every other condition that has analysed runs, in
        :data:`~lamarckctl.conditions.ALL_CONDITIONS` order."""
        if self.shown is not None:
            return self.shown
        extra = [c for c in ALL_CONDITIONS if not c.in_paper and self.series[c].n_runs > 0]
        return CONDITIONS + tuple(extra)

    @property
    def inheritances(self) -> tuple[str, ...]:
        """The inheritances of :attr:`conditions`, each once, in order."""
        return tuple(dict.fromkeys(c.inheritance for c in self.conditions))

    @property
    def paired_inheritances(self) -> tuple[str, ...]:
        """The inheritances shown with both objectives (pure and novelty): the Figs. 2 and 5."""
        shown = set(self.conditions)
        return tuple(
            i for i in self.inheritances if {Condition(i, False), Condition(i, True)} <= shown
        )

    def showing(self, conditions: Sequence[Condition]) -> AnalysisData:
        """The same data, with figures and tables showing ``conditions`` (in that order)."""
        return replace(self, shown=tuple(dict.fromkeys(conditions)))

    @property
    def n_generations(self) -> int:
        """Number of generation columns (G+1, generation 0 included)."""
        return int(next(iter(self.series.values())).mean_fitness.shape[1])

    @property
    def generations(self) -> np.ndarray:
        """The generation numbers 0..G."""
        return np.arange(self.n_generations)
