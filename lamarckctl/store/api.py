"""The ``Store``: open a store, and write and read experiments and runs as frozen values.

Every write is one transaction: a finished individual with all it leaves behind, or one
generation boundary; a reader never sees half of either. Individuals, generations and SQL are
in the mixins of :mod:`lamarckctl.store.individuals` and :mod:`lamarckctl.store.generations`;
this module holds opening, experiments, runs and the driver's claim on a run.
"""

from __future__ import annotations

import json
import platform
from importlib import metadata
from pathlib import Path
from typing import Any

from sqlalchemy import func, select

from lamarckctl.conditions import Condition
from lamarckctl.errors import ConfigError, NotFoundError, RunStateError, StoreError
from lamarckctl.store.arithmetic import ArithmeticMixin
from lamarckctl.store.base import Clock, StoreBase, from_db_time, utc_now
from lamarckctl.store.curation import CurationMixin, experiment_tags, run_tags
from lamarckctl.store.generations import GenerationsMixin
from lamarckctl.store.imports import ImportMixin
from lamarckctl.store.individuals import IndividualsMixin
from lamarckctl.store.migrate import migrate_engine, probe_revision
from lamarckctl.store.models import Base, Experiment, Individual, Run
from lamarckctl.store.records import (
    MAX_INTEGER,
    MAX_NAME_LENGTH,
    VERSION_KEYS,
    ExperimentRecord,
    Inheritance,
    RunActivity,
    RunRecord,
    RunStatus,
)
from lamarckctl.store.runrecords import find_by_key, run_status
from lamarckctl.store.schema import (
    check_revision,
    head_revision,
    make_engine,
    resolve,
)

__all__ = ["Store", "installed_versions", "check_experiment_name"]


def installed_versions() -> dict[str, str | None]:
    """The versions an experiment records (:data:`VERSION_KEYS`), read from package metadata."""
    out: dict[str, str | None] = {}
    for key in VERSION_KEYS:
        if key == "python":
            out[key] = platform.python_version()
            continue
        try:
            out[key] = metadata.version(key)
        except metadata.PackageNotFoundError:
            out[key] = None
    return out


def check_experiment_name(name: str) -> None:
    """Refuse a name a user could not type back: empty, too long, control characters, digits.

    An all-digit name would be read as an id by ``--experiment``.

    Raises:
        ConfigError: naming the rule the name breaks.
    """
    if not name.strip():
        raise ConfigError("experiment name must not be empty")
    if len(name) > MAX_NAME_LENGTH:
        raise ConfigError(
            f"experiment name must be at most {MAX_NAME_LENGTH} characters, got {len(name)}"
        )
    if name != name.strip() or any(not ch.isprintable() for ch in name):
        raise ConfigError(
            f"experiment name {name!r} has leading or trailing spaces or control characters"
        )
    if name.isascii() and name.isdigit():
        raise ConfigError(
            f"experiment name {name!r} is all digits, which --experiment reads as an id; "
            "give it a letter"
        )


class Store(
    CurationMixin, ImportMixin, IndividualsMixin, GenerationsMixin, ArithmeticMixin, StoreBase
):
    """An experiment store. Make one with :meth:`Store.open`; close it (or use ``with``).

    A Store may be used from several threads of one process (a driver's heartbeat thread, say)
    when it is a file; an in-memory store has one connection and is for one thread.
    """

    # -- opening -------------------------------------------------------------------------------
    @classmethod
    def open(
        cls,
        url_or_path: str | Path,
        *,
        create: bool = False,
        readonly: bool = False,
        clock: Clock | None = None,
    ) -> Store:
        """Open a store.

        Args:
            url_or_path: a SQLite file path, ``:memory:`` (always a new store), or a SQLAlchemy
                URL (``sqlite:///path``, ``postgresql://...``).
            create: make a new store (at the head revision) if the file is missing or an empty
                database; an existing store is opened as it is.
            readonly: open without write access (SQLite ``mode=ro``); every write refuses.
            clock: the source of UTC times (tests pass a fake one).

        Raises:
            StoreError: no such file (and not ``create``), not a lamarckctl store, or corrupt.
            SchemaVersionError: the store's revision is older (run ``lamarckctl db upgrade``) or
                newer (written by a newer lamarckctl) than this lamarckctl's. A refused store is
                not modified.
        """
        target = resolve(url_or_path)
        label = target.label
        if readonly and create:
            raise ConfigError("a store cannot be opened both read-only and with create=True")
        if target.memory:
            engine = make_engine(target, readonly=False)
            migrate_engine(engine, target)
            return cls(engine, target, readonly=readonly, clock=clock or utc_now)
        if target.path is not None:
            if target.path.is_dir():
                raise StoreError(f"{label} is a directory, not a store file")
            if not target.path.exists():
                if not create:
                    raise NotFoundError(
                        f"no store at {label}; create one with `lamarckctl db upgrade {label}`"
                    )
                revision = None
            else:
                # Probe read-only first: refusing a store must not touch a byte of it.
                revision = probe_revision(target)
        else:
            revision = probe_revision(target)
        if not (revision is None and create):
            check_revision(revision, label)
        engine = make_engine(target, readonly=readonly, create=create)
        if revision is None:
            migrate_engine(engine, target)
        return cls(engine, target, readonly=readonly, clock=clock or utc_now)

    def __enter__(self) -> Store:
        return self

    @property
    def revision(self) -> str:
        """The schema revision (always this lamarckctl's head: other stores do not open)."""
        return head_revision()

    # -- experiments ---------------------------------------------------------------------------
    def create_experiment(
        self, name: str, config: dict[str, Any], versions: dict[str, str | None] | None = None
    ) -> ExperimentRecord:
        """Record a new experiment.

        Args:
            name: a unique name.
            config: the resolved config as a JSON object.
            versions: package versions by :data:`VERSION_KEYS` key; None records the installed
                ones (:func:`installed_versions`).

        Raises:
            ConfigError: a name that breaks :func:`check_experiment_name` or is taken, a config
                that is not JSON, or an unknown version key.
        """
        check_experiment_name(name)
        try:
            json.dumps(config, allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"experiment config must be plain JSON: {exc}") from None
        versions = installed_versions() if versions is None else dict(versions)
        unknown = sorted(set(versions) - set(VERSION_KEYS))
        if unknown:
            raise ConfigError(
                f"unknown version keys {', '.join(unknown)}; expected {', '.join(VERSION_KEYS)}"
            )
        with self._write() as s:
            taken = s.scalar(select(Experiment.id).where(Experiment.name == name))
            if taken is not None:
                raise ConfigError(
                    f"an experiment named {name!r} already exists (id {taken}); choose another name"
                )
            row = Experiment(
                name=name,
                config=config,
                created_at=self._now_db(),
                **{f"{k}_version": versions.get(k) for k in VERSION_KEYS},
            )
            s.add(row)
            s.flush()
            return _experiment(row, ())

    def get_experiment(self, key: int | str) -> ExperimentRecord:
        """The experiment with id ``key`` (int) or name ``key`` (str).

        Raises:
            NotFoundError: there is none.
        """
        with self._read() as s:
            if isinstance(key, int) and not 0 <= key <= MAX_INTEGER:
                row = None
            else:
                column = Experiment.id if isinstance(key, int) else Experiment.name
                row = s.scalar(select(Experiment).where(column == key))
            if row is None:
                raise NotFoundError(
                    f"no experiment {key!r} in {self.label}; "
                    "`lamarckctl inspect experiments` lists them"
                )
            return _experiment(row, experiment_tags(s, [row.id]).get(row.id, ()))

    def find_experiment(self, key: str) -> ExperimentRecord:
        """The experiment a user named with ``key``: an id when it is all digits, else a name.

        New names are never all digits (:func:`check_experiment_name`); one made by an older
        lamarckctl is still found by name when no experiment has that id.

        Raises:
            ConfigError: an empty ``key``.
            NotFoundError: no experiment has that id or name.
        """
        return find_by_key(key, self.get_experiment)

    def list_experiments(self) -> list[ExperimentRecord]:
        """Every experiment, oldest first."""
        with self._read() as s:
            rows = list(s.scalars(select(Experiment).order_by(Experiment.id)))
            tags = experiment_tags(s, [r.id for r in rows])
            return [_experiment(r, tags.get(r.id, ())) for r in rows]

    # -- runs ----------------------------------------------------------------------------------
    def create_run(
        self, experiment_id: int, inheritance: Inheritance | str, novelty: bool, seed: int
    ) -> RunRecord:
        """Record a new run (status ``created``) of one condition with one root seed.

        Raises:
            ConfigError: an unknown inheritance or a negative seed.
            StoreError: no such experiment, or that condition already has a run with this seed.
        """
        inh = _inheritance(inheritance)
        if not 0 <= seed <= MAX_INTEGER:
            raise ConfigError(f"seed must be 0..{MAX_INTEGER}, got {seed}")
        with self._write() as s:
            if s.get(Experiment, experiment_id) is None:
                raise NotFoundError(f"no experiment with id {experiment_id} in {self.label}")
            clash = s.scalar(
                select(Run.id).where(
                    Run.experiment_id == experiment_id,
                    Run.inheritance == inh.value,
                    Run.novelty == bool(novelty),
                    Run.seed == seed,
                )
            )
            if clash is not None:
                raise StoreError(
                    f"experiment {experiment_id} already has a "
                    f"{Condition(inh.value, bool(novelty)).label} run with seed {seed} "
                    f"(run {clash}); "
                    "use next_unused_seed or resume that run"
                )
            row = Run(
                experiment_id=experiment_id,
                inheritance=inh.value,
                novelty=bool(novelty),
                seed=int(seed),
                status=RunStatus.CREATED.value,
                created_at=self._now_db(),
            )
            s.add(row)
            s.flush()
            return _run(row, ())

    def get_run(self, run_id: int) -> RunRecord:
        """The run with this id. Raises StoreError if there is none."""
        with self._read() as s:
            return _run(self._run_row(s, run_id), run_tags(s, [run_id]).get(run_id, ()))

    def list_runs(
        self, experiment_id: int | None = None, status: RunStatus | str | None = None
    ) -> list[RunRecord]:
        """Runs, optionally of one experiment and/or in one status, in id order."""
        stmt = select(Run).order_by(Run.id)
        if experiment_id is not None:
            stmt = stmt.where(Run.experiment_id == experiment_id)
        if status is not None:
            stmt = stmt.where(Run.status == run_status(status).value)
        with self._read() as s:
            rows = list(s.scalars(stmt))
            tags = run_tags(s, [r.id for r in rows])
            return [_run(r, tags.get(r.id, ())) for r in rows]

    def run_counts(self) -> dict[int, dict[str, int]]:
        """Runs per experiment and status: ``{experiment id: {status: count}}`` (no zeros)."""
        stmt = select(Run.experiment_id, Run.status, func.count()).group_by(
            Run.experiment_id, Run.status
        )
        out: dict[int, dict[str, int]] = {}
        with self._read() as s:
            for exp_id, status, n in s.execute(stmt):
                out.setdefault(int(exp_id), {})[str(status)] = int(n)
        return out

    def run_activity(self, run_id: int, recent: int = 30) -> RunActivity:
        """Individuals committed per generation, and the commit times of the latest lifetimes.

        Args:
            run_id: the run.
            recent: how many of the latest lifetimes' commit times to return.
        """
        learned = Individual.wall_s.is_not(None)
        with self._read() as s:
            self._run_row(s, run_id)
            per_gen = s.execute(
                select(Individual.birth_generation, func.count())
                .where(Individual.run_id == run_id)
                .group_by(Individual.birth_generation)
            ).all()
            n_learned, mean_wall = s.execute(
                select(func.count(), func.avg(Individual.wall_s)).where(
                    Individual.run_id == run_id, learned
                )
            ).one()
            times = s.scalars(
                select(Individual.created_at)
                .where(Individual.run_id == run_id, learned)
                .order_by(Individual.id.desc())
                .limit(recent)
            ).all()
        return RunActivity(
            per_generation={int(g): int(n) for g, n in per_gen},
            learned=int(n_learned),
            recent=tuple(t for t in (from_db_time(x) for x in reversed(times)) if t is not None),
            mean_wall_s=None if mean_wall is None else float(mean_wall),
        )

    def next_unused_seed(
        self, experiment_id: int, inheritance: Inheritance | str, novelty: bool, start: int = 0
    ) -> int:
        """The smallest seed ≥ ``start`` that this condition of the experiment has not used."""
        inh = _inheritance(inheritance)
        with self._read() as s:
            used = set(
                s.scalars(
                    select(Run.seed).where(
                        Run.experiment_id == experiment_id,
                        Run.inheritance == inh.value,
                        Run.novelty == bool(novelty),
                    )
                )
            )
        seed = start
        while seed in used:
            seed += 1
        return seed

    def set_run_status(
        self, run_id: int, status: RunStatus | str, message: str | None = None
    ) -> RunRecord:
        """Set a run's status by hand (e.g. mark a dead driver's run ``interrupted``).

        ``running`` is only reached through :meth:`claim_run`. ``done`` and ``failed`` set
        ``finished_at``.

        Raises:
            RunStateError: asked for ``running``.
        """
        st = run_status(status)
        if st is RunStatus.RUNNING:
            raise RunStateError("a run becomes running only when a driver claims it (claim_run)")
        with self._write() as s:
            row = self._run_row(s, run_id)
            row.status = st.value
            row.message = message
            if st in (RunStatus.DONE, RunStatus.FAILED):
                row.finished_at = self._now_db()
            self._claims.pop(run_id, None)
            s.flush()
            return _run(row, run_tags(s, [run_id]).get(run_id, ()))

    # -- the driver's claim on a run -----------------------------------------------------------
    def claim_run(
        self, run_id: int, host: str, pid: int, stale_after_s: float = 120.0
    ) -> RunRecord:
        """Make this process the run's driver: status ``running``, heartbeat now.

        A run held by another driver whose last heartbeat is younger than ``stale_after_s`` is
        refused; an older heartbeat means that driver died, and the run is taken over.

        Raises:
            RunStateError: the run is done, or another live driver holds it.
        """
        with self._write() as s:
            row = self._run_row(s, run_id)
            now = self._now_db()
            if row.status == RunStatus.DONE.value:
                raise RunStateError(f"run {run_id} is done; there is nothing left to run")
            mine = (row.driver_host, row.driver_pid) == (host, pid)
            if row.status == RunStatus.RUNNING.value and not mine and row.heartbeat_at is not None:
                age = (now - row.heartbeat_at).total_seconds()
                if age < stale_after_s:
                    raise RunStateError(
                        f"run {run_id} is being driven by {row.driver_host} pid {row.driver_pid} "
                        f"(last heartbeat {age:.0f} s ago); stop that driver, or wait until its "
                        f"heartbeat is {stale_after_s:.0f} s old"
                    )
            row.status = RunStatus.RUNNING.value
            row.started_at = row.started_at or now
            row.finished_at = None
            row.driver_host, row.driver_pid, row.heartbeat_at = host, int(pid), now
            row.message = None
            s.flush()
            self._claims[run_id] = (host, int(pid))
            return _run(row, run_tags(s, [run_id]).get(run_id, ()))

    def heartbeat(self, run_id: int) -> None:
        """Tell the store this driver is alive.

        Raises:
            RunStateError: this Store never claimed the run, or another driver has taken it over
                (then this driver must stop writing).
        """
        with self._write() as s:
            self._check_claim(s, run_id).heartbeat_at = self._now_db()

    def release_run(
        self, run_id: int, status: RunStatus | str, message: str | None = None
    ) -> RunRecord:
        """End this driver's claim, leaving the run ``interrupted``, ``done`` or ``failed``.

        Raises:
            RunStateError: another status was asked for, or the claim is not this Store's.
        """
        st = run_status(status)
        if st not in (RunStatus.INTERRUPTED, RunStatus.DONE, RunStatus.FAILED):
            raise RunStateError(f"a released run is interrupted, done or failed, not {st.value}")
        with self._write() as s:
            row = self._check_claim(s, run_id)
            row.status = st.value
            row.message = message
            if st in (RunStatus.DONE, RunStatus.FAILED):
                row.finished_at = self._now_db()
            s.flush()
            self._claims.pop(run_id, None)
            return _run(row, run_tags(s, [run_id]).get(run_id, ()))

    def count_rows(self) -> dict[str, int]:
        """Row counts of the main tables (for ``lamarckctl db current`` and tests)."""
        tables = (
            "experiment",
            "run",
            "individual",
            "parent_link",
            "population",
            "archive",
            "cma_state",
            "learning_curve",
            "best_params",
            "experiment_tag",
            "run_tag",
        )
        with self._read() as s:
            return {
                t: int(s.scalar(select(func.count()).select_from(Base.metadata.tables[t])) or 0)
                for t in tables
            }


def _inheritance(value: Inheritance | str) -> Inheritance:
    try:
        return Inheritance(value)
    except ValueError:
        raise ConfigError(
            f"inheritance must be one of {', '.join(i.value for i in Inheritance)}, "
            f"got {getattr(value, 'value', value)!r}"
        ) from None


def _experiment(row: Experiment, tags: tuple[str, ...]) -> ExperimentRecord:
    created = from_db_time(row.created_at)
    assert created is not None
    return ExperimentRecord(
        id=row.id,
        name=row.name,
        config=dict(row.config),
        created_at=created,
        versions={k: getattr(row, f"{k}_version") for k in VERSION_KEYS},
        note=row.note,
        tags=tags,
    )


def _run(row: Run, tags: tuple[str, ...]) -> RunRecord:
    created = from_db_time(row.created_at)
    assert created is not None
    return RunRecord(
        id=row.id,
        experiment_id=row.experiment_id,
        inheritance=Inheritance(row.inheritance),
        novelty=bool(row.novelty),
        seed=row.seed,
        status=RunStatus(row.status),
        current_generation=row.current_generation,
        created_at=created,
        started_at=from_db_time(row.started_at),
        finished_at=from_db_time(row.finished_at),
        driver_host=row.driver_host,
        driver_pid=row.driver_pid,
        heartbeat_at=from_db_time(row.heartbeat_at),
        message=row.message,
        note=row.note,
        tags=tags,
        generations=row.generations,
    )
