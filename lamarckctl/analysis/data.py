"""Reading an experiment's store: the only part of the analysis that sees a store.

What is read (SPEC §9):

- every run of the experiment, with its condition, seed and status; by default only runs that
  are ``done`` are *analysed* (``include_unfinished`` analyses the others at their last committed
  generation);
- per analysed run and generation, the ``generation_stats`` view: mean and max locomotion fitness
  of P_g and the mean donor–offspring descriptor distance of the offspring born in g;
- every *analysed offspring*: born in generation ≥ 1, viable, learned (status ``ok``), with its
  initial fitness, locomotion fitness and the descriptor distance of its donor link.

:func:`read_tables` reads the main tables of one experiment as they are, for export.

The offspring are read with one read-only SELECT over the store's public tables
(``individual``, ``parent_link``, ``run``; see docs/store.md), not one query per individual: an
experiment at paper scale has over 120 000 of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from lamarckctl.analysis.tidy import AnalysisData, Offspring, RunSeries, RunSummary
from lamarckctl.conditions import ALL_CONDITIONS, Condition
from lamarckctl.errors import ConfigError
from lamarckctl.store import choice as store_choice
from lamarckctl.store.api import Store
from lamarckctl.store.records import ExperimentRecord, RunRecord, RunStatus

__all__ = [
    "load",
    "load_path",
    "OFFSPRING_SQL",
    "BEST_SQL",
    "Table",
    "TABLE_SQL",
    "DEFAULT_TABLES",
    "CONDITION_COLUMNS",
    "is_timestamp",
    "read_tables",
]

#: The analysed offspring of one experiment (SPEC §9): born in generation ≥ 1, viable and learned,
#: with the descriptor distance of the donor link.
OFFSPRING_SQL = """
SELECT c.id, c.run_id, c.birth_generation, c.initial_fitness, c.fitness,
       l.descriptor_distance
FROM individual AS c
JOIN parent_link AS l ON l.child_id = c.id AND l.donor
JOIN run AS r ON r.id = c.run_id
WHERE r.experiment_id = :experiment
  AND c.birth_generation >= 1
  AND c.viable AND c.status = 'ok'
  AND c.initial_fitness IS NOT NULL AND c.fitness IS NOT NULL
  AND l.descriptor_distance IS NOT NULL
ORDER BY c.id
"""


#: The best individual of every run of one experiment, as ``Store.best_individual`` means it:
#: viable and learned (status ``ok``), highest locomotion fitness, the lowest id of a tie.
BEST_SQL = """
SELECT run_id, id, fitness FROM (
    SELECT i.run_id, i.id, i.fitness,
           ROW_NUMBER() OVER (PARTITION BY i.run_id ORDER BY i.fitness DESC, i.id) AS place
    FROM individual AS i
    JOIN run AS r ON r.id = i.run_id
    WHERE r.experiment_id = :experiment AND i.status = 'ok' AND i.fitness IS NOT NULL
)
WHERE place = 1
"""


def _planned_generations(config: dict[str, Any]) -> int:
    # As the driver reads it (a key the stored config lacks takes its default), and whether or
    # not today's rules accept the rest of the config: reading a store never depends on them.
    from lamarckctl.config import read_stored_config

    value = read_stored_config(config).config.evolution.generations
    return value if isinstance(value, int) and value >= 0 else 0


def _series(store: Store, runs: list[RunRecord], n_columns: int) -> RunSeries:
    """Per-generation arrays of ``runs`` (one row each), up to each run's last generation."""
    mean_f = np.full((len(runs), n_columns), np.nan)
    max_f = np.full((len(runs), n_columns), np.nan)
    dist = np.full((len(runs), n_columns), np.nan)
    final_mean = np.full(len(runs), np.nan)
    final_max = np.full(len(runs), np.nan)
    for i, run in enumerate(runs):
        last = run.current_generation if run.current_generation is not None else -1
        for row in store.generation_stats(run.id):
            g = row.generation
            if g > last or g >= n_columns:
                continue  # a boundary being written after the run record was read
            mean_f[i, g] = np.nan if row.mean_fitness is None else row.mean_fitness
            max_f[i, g] = np.nan if row.max_fitness is None else row.max_fitness
            if row.mean_parent_distance is not None:
                dist[i, g] = row.mean_parent_distance
        if last >= 0:
            final_mean[i], final_max[i] = mean_f[i, last], max_f[i, last]
    return RunSeries(tuple(r.id for r in runs), mean_f, max_f, dist, final_mean, final_max)


def load(
    store: Store, experiment: str | None = None, include_unfinished: bool = False
) -> AnalysisData:
    """Read the tidy analysis data of one experiment.

    Args:
        store: an open store (read-only is enough).
        experiment: experiment name or id; default the newest experiment.
        include_unfinished: analyse runs that are not ``done`` too, at their last committed
            generation (runs without even P_0 are never analysed).

    Raises:
        StoreError: no experiment, or no such experiment.
    """
    exp = store_choice.choose_experiment(store, experiment).experiment
    runs = store.list_runs(exp.id)
    planned = _planned_generations(exp.config)
    observed = max((r.current_generation or 0) for r in runs) if runs else 0
    n_columns = max(planned, observed) + 1

    def analysed(run: RunRecord) -> bool:
        if run.current_generation is None:
            return False
        return include_unfinished or run.status is RunStatus.DONE

    series: dict[Condition, RunSeries] = {}
    for cond in ALL_CONDITIONS:
        chosen = [r for r in runs if r.condition == cond and analysed(r)]
        series[cond] = _series(store, chosen, n_columns)
    best = {
        run_id: (iid, fit)
        for run_id, iid, fit in store.query(BEST_SQL, {"experiment": exp.id}).rows
    }
    summaries = tuple(
        RunSummary(
            run_id=r.id,
            condition=r.condition,
            seed=r.seed,
            status=r.status.value,
            generations_done=-1 if r.current_generation is None else r.current_generation,
            generations_planned=r.planned_generations(planned),
            analysed=analysed(r),
            best_individual=best.get(r.id, (None, None))[0],
            best_fitness=best.get(r.id, (None, None))[1],
        )
        for r in runs
    )
    cond_index = {r.id: ALL_CONDITIONS.index(r.condition) for r in runs if analysed(r)}
    last = {r.id: r.current_generation for r in runs if analysed(r)}
    result = store.query(OFFSPRING_SQL, {"experiment": exp.id})
    rows = [
        (iid, run_id, cond_index[run_id], gen, init, fit, dist)
        for iid, run_id, gen, init, fit, dist in result.rows
        # offspring of a generation whose boundary is not committed yet are left out
        if run_id in cond_index and gen <= (last[run_id] or 0)
    ]
    return AnalysisData(
        experiment=exp.name,
        runs=summaries,
        series=series,
        offspring=Offspring.from_rows(rows),
        config=exp.config,
        versions={k: v for k, v in exp.versions.items() if v is not None},
    )


def load_path(
    path: str | Path, experiment: str | None = None, include_unfinished: bool = False
) -> AnalysisData:
    """Open the store at ``path`` read-only and :func:`load` it.

    Raises:
        StoreError: no store at ``path``, or see :func:`load`.
    """
    with Store.open(path, readonly=True) as store:
        return load(store, experiment, include_unfinished)


# -- the main tables, for export -----------------------------------------------------------------
@dataclass(frozen=True)
class Table:
    """One exported table: column names and rows of plain Python values."""

    name: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]


_RUNS_OF = "SELECT id FROM run WHERE experiment_id = :experiment"
#: The condition of a row's run, as columns: joined on ``r`` (run) and ``e`` (experiment).
_CONDITION = (
    "e.name AS experiment, r.inheritance || ',' || "
    "CASE WHEN r.novelty THEN 'novelty' ELSE 'no-novelty' END AS condition, "
    "r.inheritance AS inheritance, "
    "CASE WHEN r.novelty THEN 'novelty' ELSE 'locomotion' END AS objective, r.seed AS seed"
)
_OF_RUN = "JOIN run AS r ON r.id = {}.run_id JOIN experiment AS e ON e.id = r.experiment_id"
#: Table name → SELECT of that table's rows belonging to one experiment (binary columns left out).
#: ``individual``, ``population`` and ``generation_stats`` carry their run's condition too
#: (:data:`CONDITION_COLUMNS`), so a data frame of one of them can be grouped without a join.
TABLE_SQL: dict[str, str] = {
    "experiment": "SELECT * FROM experiment WHERE id = :experiment",
    "run": "SELECT * FROM run WHERE experiment_id = :experiment ORDER BY id",
    "individual": (
        f"SELECT i.*, {_CONDITION} FROM individual AS i {_OF_RUN.format('i')} "
        "WHERE r.experiment_id = :experiment ORDER BY i.id"
    ),
    "parent_link": (
        "SELECT l.* FROM parent_link AS l JOIN individual AS c ON c.id = l.child_id "
        f"WHERE c.run_id IN ({_RUNS_OF}) ORDER BY l.child_id, l.role"
    ),
    "population": (
        f"SELECT p.*, {_CONDITION} FROM population AS p {_OF_RUN.format('p')} "
        "WHERE r.experiment_id = :experiment ORDER BY p.run_id, p.generation, p.rank"
    ),
    "generation_stats": (
        f"SELECT g.*, {_CONDITION} FROM generation_stats AS g {_OF_RUN.format('g')} "
        "WHERE r.experiment_id = :experiment ORDER BY g.run_id, g.generation"
    ),
    "archive": (
        f"SELECT * FROM archive WHERE run_id IN ({_RUNS_OF}) "
        "ORDER BY run_id, generation, individual_id"
    ),
    "learning_curve": (
        "SELECT p.* FROM learning_curve AS p JOIN individual AS i ON i.id = p.individual_id "
        f"WHERE i.run_id IN ({_RUNS_OF}) ORDER BY p.individual_id, p.generation"
    ),
    # Where each lifetime was computed (revision 0006): the runs' and workers' arithmetic.
    "fingerprint": (
        "SELECT * FROM fingerprint WHERE key IN (SELECT fingerprint FROM run WHERE "
        "experiment_id = :experiment UNION SELECT w.fingerprint FROM worker AS w "
        f"WHERE w.run_id IN ({_RUNS_OF})) ORDER BY key"
    ),
    "worker": f"SELECT * FROM worker WHERE run_id IN ({_RUNS_OF}) ORDER BY id",
    # The researcher's labels (revision 0007), so an export carries them into another store.
    "experiment_tag": "SELECT * FROM experiment_tag WHERE experiment_id = :experiment ORDER BY tag",
    "run_tag": f"SELECT * FROM run_tag WHERE run_id IN ({_RUNS_OF}) ORDER BY run_id, tag",
}
#: The condition columns added to ``individual``, ``population`` and ``generation_stats``:
#: the experiment's name, the condition's label (``lamarck,novelty``), its inheritance, its
#: objective (``locomotion`` or ``novelty``) and the run's seed.
CONDITION_COLUMNS: tuple[str, ...] = ("experiment", "condition", "inheritance", "objective", "seed")
#: What ``lamarckctl export`` writes unless told otherwise (learning curves are large).
DEFAULT_TABLES: tuple[str, ...] = (
    "experiment", "run", "individual", "parent_link", "population", "generation_stats",
    "archive", "fingerprint", "worker", "experiment_tag", "run_tag",
)  # fmt: skip
# SQLite returns booleans as 0/1; pandas users expect True/False.
_BOOLEAN_COLUMNS = {"run": {"novelty"}, "individual": {"viable"}, "parent_link": {"donor"}}


def is_timestamp(column: str) -> bool:
    """Whether a column holds a time: the store names every one ``..._at`` (UTC)."""
    return column.endswith("_at")


def _timestamp(value: Any) -> Any:
    """A stored time (naive UTC text, ``2025-01-01 12:00:00.000000``) as an aware datetime."""
    if value is None or isinstance(value, datetime):
        return value
    return datetime.fromisoformat(str(value)).replace(tzinfo=UTC)


def read_tables(
    store: Store, experiment: str | None = None, tables: tuple[str, ...] = DEFAULT_TABLES
) -> tuple[ExperimentRecord, list[Table]]:
    """Read the rows of ``tables`` that belong to one experiment.

    Values are plain Python: booleans as ``bool``, times (every ``..._at`` column) as aware
    UTC ``datetime``, the rest as SQLite gives them.

    Raises:
        ConfigError: an unknown table name.
        StoreError: no experiment, or no such experiment.
    """
    unknown = [t for t in tables if t not in TABLE_SQL]
    if unknown:
        raise ConfigError(f"table {unknown[0]!r} is unknown; use some of {', '.join(TABLE_SQL)}")
    exp = store_choice.choose_experiment(store, experiment).experiment
    out = []
    for name in tables:
        result = store.query(TABLE_SQL[name], {"experiment": exp.id})
        bools = {i for i, c in enumerate(result.columns) if c in _BOOLEAN_COLUMNS.get(name, ())}
        times = {i for i, c in enumerate(result.columns) if is_timestamp(c)}
        rows = result.rows
        if bools or times:
            rows = tuple(
                tuple(
                    (bool(v) if v is not None else v)
                    if i in bools
                    else _timestamp(v)
                    if i in times
                    else v
                    for i, v in enumerate(r)
                )
                for r in rows
            )
        out.append(Table(name, result.columns, rows))
    return exp, out
