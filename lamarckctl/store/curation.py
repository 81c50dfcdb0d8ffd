"""What a researcher does to the record: notes and tags, extending a run, removing runs.

None of these change what a run computed. Notes and tags are labels beside the data
(``experiment.note``, ``run.note``, ``experiment_tag``, ``run_tag``); extending a finished run
only raises the generations it is planned for (``run.generations``), so the driver carries on
from its last generation exactly as it would have had the run been planned longer; removing
deletes a run (or an experiment with its runs) and every row it owns, in one transaction.

What a run owns is found from the schema itself: every table with a foreign key into ``run``,
into those tables, and so on down (``individual``, ``parent_link``, ``cma_state``, ...). A table
added by a later revision is covered without a change here; a row the walk missed would make
the foreign keys refuse the whole removal, never leave half of it.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Sequence
from datetime import datetime
from typing import Any

from sqlalchemy import ColumnElement, Table, delete, false, func, or_, select
from sqlalchemy.orm import Session

from lamarckctl.bounds import MAX_GENERATIONS
from lamarckctl.errors import ConfigError, NotFoundError, RunStateError
from lamarckctl.store.base import StoreBase, to_db_time
from lamarckctl.store.models import Base, Experiment, ExperimentTag, Run, RunTag
from lamarckctl.store.records import MAX_INTEGER, MAX_NOTE_LENGTH, MAX_TAG_LENGTH, RunStatus
from lamarckctl.store.runrecords import IMPORTED

__all__ = ["CurationMixin", "check_tag", "check_note", "experiment_tags", "run_tags"]


def check_tag(tag: str) -> str:
    """Refuse a tag a user could not type back or select by: empty, too long, spaces, commas.

    Raises:
        ConfigError: naming the rule the tag breaks.
    """
    if not tag or len(tag) > MAX_TAG_LENGTH:
        raise ConfigError(f"tag {tag[:20]!r}: must be 1..{MAX_TAG_LENGTH} characters")
    if any(ch.isspace() or ch == "," or not ch.isprintable() for ch in tag):
        raise ConfigError(
            f"tag {tag!r}: has a space, a comma or a control character; use letters, digits "
            "and signs such as - _ . : /"
        )
    return tag


def check_note(note: str) -> str:
    """Refuse an empty or overlong note (clearing a note is its own request).

    Raises:
        ConfigError: naming the rule the note breaks.
    """
    if not note.strip():
        raise ConfigError("note: empty; give a text (or clear the note)")
    if len(note) > MAX_NOTE_LENGTH:
        raise ConfigError(f"note: at most {MAX_NOTE_LENGTH} characters, got {len(note)}")
    return note


def experiment_tags(s: Session, ids: Sequence[int]) -> dict[int, tuple[str, ...]]:
    """The tags of the experiments ``ids``, sorted, by experiment id (untagged ones absent)."""
    return _tags(s, ExperimentTag.experiment_id, ExperimentTag.tag, ids)


def run_tags(s: Session, ids: Sequence[int]) -> dict[int, tuple[str, ...]]:
    """The tags of the runs ``ids``, sorted, by run id (untagged ones absent)."""
    return _tags(s, RunTag.run_id, RunTag.tag, ids)


def _tags(s: Session, owner: Any, tag: Any, ids: Sequence[int]) -> dict[int, tuple[str, ...]]:
    out: dict[int, list[str]] = {}
    if not ids:
        return {}
    stmt = select(owner, tag).order_by(tag)
    if len(ids) <= 500:  # a list of ids in the statement; else every tag (there are few)
        stmt = stmt.where(owner.in_(list(ids)))
    wanted = set(ids)
    for key, text in s.execute(stmt):
        if key in wanted:
            out.setdefault(int(key), []).append(str(text))
    return {k: tuple(v) for k, v in out.items()}


def _owned(root: Table, where: ColumnElement[bool]) -> list[tuple[Table, ColumnElement[bool]]]:
    """Every table holding rows owned by the rows of ``root`` chosen by ``where``, with the
    condition choosing those rows; parents before children (``root`` first)."""
    chosen: dict[Table, ColumnElement[bool]] = {root: where}
    for table in Base.metadata.sorted_tables:  # parents before children
        if table is root:
            continue
        hits = [
            fk.parent.in_(select(fk.column).where(chosen[fk.column.table]))
            for fk in table.foreign_keys
            if fk.column.table in chosen
        ]
        if hits:
            chosen[table] = or_(*hits)
    return list(chosen.items())


class CurationMixin(StoreBase):
    """Notes, tags, extension and removal (see the module)."""

    # -- notes and tags --------------------------------------------------------------------------
    def set_experiment_note(self, experiment_id: int, note: str | None) -> None:
        """Set (or with None clear) the note of an experiment.

        Raises:
            ConfigError: an empty or overlong note.
            NotFoundError: no such experiment.
        """
        text = None if note is None else check_note(note)
        with self._write() as s:
            self._experiment_row(s, experiment_id).note = text

    def set_run_note(self, run_id: int, note: str | None) -> None:
        """Set (or with None clear) the note of a run.

        Raises:
            ConfigError: an empty or overlong note.
            NotFoundError: no such run.
        """
        text = None if note is None else check_note(note)
        with self._write() as s:
            self._run_row(s, run_id).note = text

    def tag_experiment(
        self, experiment_id: int, add: Iterable[str] = (), remove: Iterable[str] = ()
    ) -> tuple[str, ...]:
        """Add and remove tags of an experiment; its tags afterwards, sorted.

        Adding a tag it has, or removing one it lacks, changes nothing.

        Raises:
            ConfigError: a tag that breaks :func:`check_tag`.
            NotFoundError: no such experiment.
        """
        plus, minus = [check_tag(t) for t in add], [check_tag(t) for t in remove]
        with self._write() as s:
            self._experiment_row(s, experiment_id)
            return self._retag(s, ExperimentTag, "experiment_id", experiment_id, plus, minus)

    def tag_run(
        self, run_id: int, add: Iterable[str] = (), remove: Iterable[str] = ()
    ) -> tuple[str, ...]:
        """Add and remove tags of a run; its tags afterwards, sorted (see :meth:`tag_experiment`).

        Raises:
            ConfigError: a tag that breaks :func:`check_tag`.
            NotFoundError: no such run.
        """
        plus, minus = [check_tag(t) for t in add], [check_tag(t) for t in remove]
        with self._write() as s:
            self._run_row(s, run_id)
            return self._retag(s, RunTag, "run_id", run_id, plus, minus)

    @staticmethod
    def _retag(
        s: Session, model: type, column: str, key: int, plus: list[str], minus: list[str]
    ) -> tuple[str, ...]:
        owner = getattr(model, column)
        have = set(s.scalars(select(model.tag).where(owner == key)))  # type: ignore[attr-defined]
        for tag in dict.fromkeys(plus):
            if tag not in have:
                s.add(model(**{column: key, "tag": tag}))
                have.add(tag)
        gone = [t for t in dict.fromkeys(minus) if t in have]
        if gone:
            s.execute(delete(model).where(owner == key, model.tag.in_(gone)))  # type: ignore[attr-defined]
        return tuple(sorted(have - set(gone)))

    def _experiment_row(self, s: Session, experiment_id: int) -> Experiment:
        row = s.get(Experiment, experiment_id) if 0 <= experiment_id <= MAX_INTEGER else None
        if row is None:
            raise NotFoundError(
                f"no experiment with id {experiment_id} in {self.label}; "
                "`lamarckctl inspect experiments` lists them"
            )
        return row

    # -- extension -------------------------------------------------------------------------------
    def extend_run(self, run_id: int, generations: int, experiment_generations: int) -> None:
        """Plan a run for more generations than it has: a done run becomes resumable.

        Nothing the run stored changes; its planned generations (``run.generations``) rise to
        ``generations``, and a done run is left ``interrupted`` (not finished) so a driver
        carries on from its last generation.

        Args:
            run_id: the run.
            generations: the generations after the initial population it is planned for now.
            experiment_generations: its experiment's ``evolution.generations`` (the plan of a
                run never extended).

        Raises:
            ConfigError: ``generations`` not above what the run is planned for, or too many.
            RunStateError: the run is being driven (``running``); stop its driver first.
            NotFoundError: no such run.
        """
        if generations > MAX_GENERATIONS:
            raise ConfigError(f"--generations: must be <= {MAX_GENERATIONS}, got {generations}")
        with self._write() as s:
            row = self._run_row(s, run_id)
            planned = experiment_generations if row.generations is None else row.generations
            if generations <= planned:
                raise ConfigError(
                    f"--generations: run {run_id} is planned for {planned} generations; give "
                    f"more than {planned} (a run is extended, never cut short)"
                )
            if (row.message or "").startswith(IMPORTED):
                raise RunStateError(
                    f"run {run_id} was imported from an export and has no CMA states or "
                    "controllers to go on from; extend it in the store it was computed in"
                )
            if row.status == RunStatus.RUNNING.value:
                raise RunStateError(
                    f"run {run_id} is running (driver {row.driver_host} pid {row.driver_pid}); "
                    "extend it when it has stopped"
                )
            row.generations = int(generations)
            if row.status == RunStatus.DONE.value:
                row.status = RunStatus.INTERRUPTED.value
                row.finished_at = None
                row.message = f"extended to {generations} generations"

    # -- removal ---------------------------------------------------------------------------------
    def owned_rows(
        self, run_ids: Sequence[int] = (), experiment_id: int | None = None
    ) -> dict[str, int]:
        """How many rows of each table removing the runs (or the experiment) would delete.

        Tables with nothing to delete are left out.

        Raises:
            NotFoundError: no such run or experiment.
        """
        root, where = self._removal_root(run_ids, experiment_id)
        out: dict[str, int] = {}
        with self._read() as s:
            for table, cond in _owned(root, where):
                n = int(s.scalar(select(func.count()).select_from(table).where(cond)) or 0)
                if n:
                    out[table.name] = n
        return out

    def remove(
        self,
        run_ids: Sequence[int] = (),
        experiment_id: int | None = None,
        *,
        stale_after_s: float = 120.0,
        known_gone: Collection[int] = (),
        now: datetime | None = None,
    ) -> dict[str, int]:
        """Delete runs, or an experiment with its runs, and every row they own; one transaction.

        Args:
            run_ids: the runs to remove (with ``experiment_id`` None).
            experiment_id: the experiment to remove, with all its runs.
            stale_after_s: a ``running`` run whose heartbeat is younger than this is held by a
                live driver, and the removal is refused.
            known_gone: runs whose driver is known dead (its pid is gone on this host): not
                held, whatever their heartbeat.
            now: the current time (UTC; tests pass one), default the store's clock.

        Returns:
            Rows deleted per table (tables with none left out).

        Raises:
            RunStateError: a run is held by a live driver; nothing was deleted.
            NotFoundError: no such run or experiment.
        """
        root, where = self._removal_root(run_ids, experiment_id)
        owned = _owned(root, where)
        out: dict[str, int] = {}
        with self._write() as s:
            run_table: Any = Run.__table__
            runs_where = dict(owned)[run_table] if root is not run_table else where
            now_db = self._now_db() if now is None else to_db_time(now)
            for row in s.scalars(select(Run).where(runs_where)):
                if row.status != RunStatus.RUNNING.value or row.id in known_gone:
                    continue
                age = (
                    None
                    if row.heartbeat_at is None
                    else (now_db - row.heartbeat_at).total_seconds()
                )
                if age is not None and age < stale_after_s:
                    raise RunStateError(
                        f"run {row.id} is held by a live driver ({row.driver_host} pid "
                        f"{row.driver_pid}, heartbeat {max(age, 0):.0f} s ago); stop that driver "
                        "(Ctrl-C or SIGTERM) before removing it; nothing was removed"
                    )
            for table, cond in reversed(owned):  # children before their parents
                result: Any = s.execute(delete(table).where(cond))
                if result.rowcount:
                    out[table.name] = int(result.rowcount)
            for run_id in self._claims.keys() & set(run_ids):
                self._claims.pop(run_id, None)
        return out

    def _removal_root(
        self, run_ids: Sequence[int], experiment_id: int | None
    ) -> tuple[Table, ColumnElement[bool]]:
        if (experiment_id is None) == (not run_ids):
            raise ConfigError("remove either runs or one experiment")
        with self._read() as s:
            if experiment_id is not None:
                self._experiment_row(s, experiment_id)
                return Experiment.__table__, Experiment.id == experiment_id  # type: ignore[return-value]
            for run_id in run_ids:
                self._run_row(s, run_id)
        ids = sorted(set(run_ids))
        return Run.__table__, Run.id.in_(ids) if ids else false()  # type: ignore[return-value]
