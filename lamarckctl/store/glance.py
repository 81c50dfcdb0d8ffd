"""A glance at a store file: its experiments and runs, read with Python's sqlite3 alone.

:class:`Glance` answers the few reads that ``inspect runs`` (and its ``--watch``) needs with the
same records and the same errors as :class:`~lamarckctl.store.api.Store` opened read-only:
experiments, runs, run counts, the ``generation_stats`` view and a run's activity. It imports
neither SQLAlchemy nor numpy, which take most of a second to load, so a command that polls a
running store starts in a fraction of one. ``tests/store/test_glance.py`` holds it to Store's
answers on the same store.

The file is opened the way ``lamarckctl query`` opens it (:func:`.quick.open_checked`: the same
read-only connection, the same revision check). Like a read-only Store, every read is one
transaction on a connection of its own, which decides afresh how to read the file (at rest or
through a driver's log), so a glance kept open (``inspect runs --watch``) follows a driver that
starts or stops.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from lamarckctl.bounds import MAX_INTEGER
from lamarckctl.errors import NotFoundError, StoreError
from lamarckctl.store.quick import connect, describe, open_checked
from lamarckctl.store.runrecords import (
    VERSION_KEYS,
    ExperimentRecord,
    GenerationStats,
    Inheritance,
    RunActivity,
    RunRecord,
    RunStatus,
    find_by_key,
    run_not_found,
    run_status,
)
from lamarckctl.store.sqlitefile import changed_since_opened

__all__ = ["Glance"]

_EXPERIMENT_COLUMNS = "id, name, config, created_at, note, " + ", ".join(
    f"{k}_version" for k in VERSION_KEYS
)
_RUN_COLUMNS = (
    "id, experiment_id, inheritance, novelty, seed, status, current_generation, created_at, "
    "started_at, finished_at, driver_host, driver_pid, heartbeat_at, message, note, generations"
)


def _time(value: str | None) -> datetime | None:
    """A stored time (naive UTC text, as SQLAlchemy writes it) as an aware UTC datetime."""
    return None if value is None else datetime.fromisoformat(value).replace(tzinfo=UTC)


def _created(value: str) -> datetime:
    created = _time(value)
    assert created is not None
    return created


class Glance:
    """A store file open read-only through sqlite3, with Store's reads of experiments and runs.

    Use it as a context manager, like ``Store.open(path, readonly=True)``.

    Raises (on opening):
        NotFoundError: no file at ``path``.
        StoreError: not a store, a store of another revision, or SQLite cannot read it.
    """

    def __init__(self, path: Path) -> None:
        self._path = path
        open_checked(path).close()

    @property
    def label(self) -> str:
        """The store's path, as messages name it."""
        return str(self._path)

    def close(self) -> None:
        """Nothing stays open between reads; here for the shape of a Store."""

    def __enter__(self) -> Glance:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def _read(self) -> Iterator[sqlite3.Connection]:
        """One read transaction (a consistent snapshot), its SQLite errors said in one line."""
        con = connect(self._path)
        try:
            try:
                con.execute("BEGIN")
                yield con
                con.execute("COMMIT")
            except sqlite3.Error as exc:
                raise describe(exc, self.label) from None
            if changed_since_opened(con):
                raise StoreError(
                    f"{self.label} changed while it was being read (a driver started writing to "
                    "it); run the command again"
                )
        finally:
            con.close()

    # -- experiments ---------------------------------------------------------------------------
    def _experiments(self, where: str = "", params: Sequence[Any] = ()) -> list[ExperimentRecord]:
        with self._read() as con:
            rows = con.execute(
                f"SELECT {_EXPERIMENT_COLUMNS} FROM experiment {where} ORDER BY id", params
            ).fetchall()
            tags = self._tags(con, "experiment_tag", "experiment_id", [r[0] for r in rows])
        return [
            ExperimentRecord(
                id=r[0],
                name=r[1],
                config=dict(json.loads(r[2])),
                created_at=_created(r[3]),
                versions=dict(zip(VERSION_KEYS, r[5:], strict=True)),
                note=r[4],
                tags=tags.get(r[0], ()),
            )
            for r in rows
        ]

    def list_experiments(self) -> list[ExperimentRecord]:
        """Every experiment, oldest first."""
        return self._experiments()

    def get_experiment(self, key: int | str) -> ExperimentRecord:
        """The experiment with id ``key`` (int) or name ``key`` (str).

        Raises:
            NotFoundError: there is none.
        """
        found: list[ExperimentRecord] = []
        if not (isinstance(key, int) and not 0 <= key <= MAX_INTEGER):
            column = "id" if isinstance(key, int) else "name"
            found = self._experiments(f"WHERE {column} = ?", (key,))
        if not found:
            raise NotFoundError(
                f"no experiment {key!r} in {self.label}; "
                "`lamarckctl inspect experiments` lists them"
            )
        return found[0]

    def find_experiment(self, key: str) -> ExperimentRecord:
        """The experiment a user named with ``key``: an id when it is all digits, else a name
        (the rule of :meth:`Store.find_experiment <lamarckctl.store.api.Store.find_experiment>`).
        """
        return find_by_key(key, self.get_experiment)

    # -- runs ----------------------------------------------------------------------------------
    def list_runs(
        self, experiment_id: int | None = None, status: RunStatus | str | None = None
    ) -> list[RunRecord]:
        """Runs, optionally of one experiment and/or in one status, in id order."""
        where: list[str] = []
        params: list[int | str] = []
        if experiment_id is not None:
            where.append("experiment_id = ?")
            params.append(experiment_id)
        if status is not None:
            params.append(run_status(status).value)
            where.append("status = ?")
        clause = f"WHERE {' AND '.join(where)}" if where else ""
        with self._read() as con:
            rows = con.execute(
                f"SELECT {_RUN_COLUMNS} FROM run {clause} ORDER BY id", params
            ).fetchall()
            tags = self._tags(con, "run_tag", "run_id", [r[0] for r in rows])
        return [
            RunRecord(
                id=r[0],
                experiment_id=r[1],
                inheritance=Inheritance(r[2]),
                novelty=bool(r[3]),
                seed=r[4],
                status=RunStatus(r[5]),
                current_generation=r[6],
                created_at=_created(r[7]),
                started_at=_time(r[8]),
                finished_at=_time(r[9]),
                driver_host=r[10],
                driver_pid=r[11],
                heartbeat_at=_time(r[12]),
                message=r[13],
                note=r[14],
                tags=tags.get(r[0], ()),
                generations=r[15],
            )
            for r in rows
        ]

    def run_counts(self) -> dict[int, dict[str, int]]:
        """Runs per experiment and status: ``{experiment id: {status: count}}`` (no zeros)."""
        out: dict[int, dict[str, int]] = {}
        with self._read() as con:
            for exp_id, status, n in con.execute(
                "SELECT experiment_id, status, count(*) FROM run GROUP BY experiment_id, status"
            ):
                out.setdefault(int(exp_id), {})[str(status)] = int(n)
        return out

    def generation_stats(self, run_id: int) -> list[GenerationStats]:
        """Rows of the ``generation_stats`` view for one run, by generation."""
        with self._read() as con:
            rows = con.execute(
                "SELECT run_id, generation, size, mean_fitness, max_fitness, "
                "mean_parent_distance FROM generation_stats WHERE run_id = ? ORDER BY generation",
                (run_id,),
            ).fetchall()
        return [GenerationStats(*r) for r in rows]

    def run_activity(self, run_id: int, recent: int = 30) -> RunActivity:
        """Individuals committed per generation, and the commit times of the latest lifetimes
        (the answer of :meth:`Store.run_activity <lamarckctl.store.api.Store.run_activity>`)."""
        with self._read() as con:
            known = 0 <= run_id <= MAX_INTEGER
            if (
                not known
                or con.execute("SELECT 1 FROM run WHERE id = ?", (run_id,)).fetchone() is None
            ):
                raise run_not_found(run_id, self.label)
            per_gen = con.execute(
                "SELECT birth_generation, count(*) FROM individual WHERE run_id = ? "
                "GROUP BY birth_generation",
                (run_id,),
            ).fetchall()
            n_learned, mean_wall = con.execute(
                "SELECT count(*), avg(wall_s) FROM individual "
                "WHERE run_id = ? AND wall_s IS NOT NULL",
                (run_id,),
            ).fetchone()
            times = con.execute(
                "SELECT created_at FROM individual WHERE run_id = ? AND wall_s IS NOT NULL "
                "ORDER BY id DESC LIMIT ?",
                (run_id, recent),
            ).fetchall()
        return RunActivity(
            per_generation={int(g): int(n) for g, n in per_gen},
            learned=int(n_learned),
            recent=tuple(t for t in (_time(x) for (x,) in reversed(times)) if t is not None),
            mean_wall_s=None if mean_wall is None else float(mean_wall),
        )

    @staticmethod
    def _tags(
        con: sqlite3.Connection, table: str, owner: str, ids: Sequence[int]
    ) -> dict[int, tuple[str, ...]]:
        if not ids:
            return {}
        out: dict[int, list[str]] = {}
        wanted = set(ids)
        for key, tag in con.execute(f"SELECT {owner}, tag FROM {table} ORDER BY tag"):
            if key in wanted:
                out.setdefault(int(key), []).append(str(tag))
        return {k: tuple(v) for k, v in out.items()}
