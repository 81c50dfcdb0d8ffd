"""Importing exports: the CSV folders ``lamarckctl export`` writes, read back into a store.

A campaign split by seed across machines, or across sessions on machines that keep nothing,
leaves one store per part. Stores are too large to commit or mail; their exports are small
(every table but the binary CMA states and controllers). :meth:`ImportMixin.import_exports`
reads such folders into one store, where ``stats``, ``plot``, ``report``, ``query`` and
``inspect`` see the parts as one experiment.

The rules:

- An experiment is matched by name: an existing one with the same config takes the imported
  runs; one with another config refuses the import. A new name makes a new experiment with the
  exported versions, note and creation time.
- Only finished (``done``) runs are imported: a run without its CMA states could never go on.
  An unfinished run refuses the import, unless ``finished_only`` leaves it out.
- A run whose condition and seed the experiment already has refuses the import: the same run
  twice would count twice in every statistic.
- Rows get new ids (runs, workers, individuals), every reference is mapped to them, and every
  value is kept exactly (floats are exported with ``repr``). The fingerprints and workers come
  along, so the store still knows where each lifetime was computed (``inspect run``); an export
  without them leaves ``individual.worker_id`` NULL. Tags come along: run tags with their
  runs, and an experiment's tags join those it has (each once).
- The whole import is one transaction: an error leaves the store as it was.
- A folder with a ``manifest.json`` (every export since it was introduced) must match it: a
  file whose SHA-256 differs from the one recorded — changed, or cut, even at a line end — is
  refused. Older exports, without one, are read as they are.

An imported run has no CMA states, learning curves (unless exported with them) or controllers,
so ``run extend`` and ``render`` refuse it with a line that says so; everything that reads
fitness, novelty, bodies and lineages works on it as on the run it came from.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sqlalchemy import JSON, Boolean, DateTime, Float, Integer, Table, func, select
from sqlalchemy.orm import Session

from lamarckctl.errors import ConfigError
from lamarckctl.store.base import StoreBase
from lamarckctl.store.curation import check_tag
from lamarckctl.store.manifest import check_manifest
from lamarckctl.store.models import Base, Experiment, Run
from lamarckctl.store.records import RunStatus
from lamarckctl.store.runrecords import IMPORTED

__all__ = ["IMPORTED_TABLES", "Export", "ImportMixin", "ImportResult", "read_export"]

#: The tables an export folder must hold, then the ones it may hold, in insertion order.
REQUIRED_TABLES: tuple[str, ...] = ("experiment", "run", "individual", "parent_link", "population")
#: ``fingerprint`` and ``worker`` keep where each lifetime was computed and ``archive`` what
#: novelty was scored against (all three exported by default); ``learning_curve`` on request.
OPTIONAL_TABLES: tuple[str, ...] = (
    "fingerprint", "worker", "archive", "learning_curve", "experiment_tag", "run_tag",
)  # fmt: skip
IMPORTED_TABLES: tuple[str, ...] = REQUIRED_TABLES + OPTIONAL_TABLES

#: Columns an export may lack: an individual's worker (NULL when the export has no workers).
_NULLED = {"individual": {"worker_id"}}


@dataclass(frozen=True)
class ImportResult:
    """What one export folder added to the store.

    Attributes:
        folder: the folder read.
        experiment: the experiment's name.
        experiment_id: its id in this store.
        created: whether the import made the experiment (else it joined an existing one).
        runs: the new ids of the imported runs, in the export's order.
        left_out: unfinished runs left out (``finished_only``): their ids in the export.
        rows: rows written per table.
    """

    folder: str
    experiment: str
    experiment_id: int
    created: bool
    runs: tuple[int, ...]
    left_out: tuple[int, ...]
    rows: dict[str, int]


@dataclass(frozen=True)
class Export:
    """One export folder's rows, as text, by table (:func:`read_export`)."""

    folder: Path
    tables: dict[str, list[dict[str, str]]]

    @property
    def experiment(self) -> dict[str, str]:
        return self.tables["experiment"][0]


def read_export(folder: Path) -> Export:
    """Read an export folder's CSV files (the tables of :data:`IMPORTED_TABLES` it has).

    Raises:
        ConfigError: not a folder, a required table missing, a table without a column this
            lamarckctl's schema has, or not exactly one experiment.
    """
    if not folder.is_dir():
        raise ConfigError(
            f"{folder} is not a folder; give the folder `lamarckctl export` wrote "
            "(OUTPUT/EXPERIMENT/, with experiment.csv in it)"
        )
    tables: dict[str, list[dict[str, str]]] = {}
    for name in IMPORTED_TABLES:
        path = folder / f"{name}.csv"
        if not path.exists():
            if name in REQUIRED_TABLES:
                if (folder / f"{name}.parquet").exists():
                    raise ConfigError(
                        f"{folder}: only CSV exports can be imported; export again with "
                        "--format csv"
                    )
                raise ConfigError(
                    f"{folder} has no {name}.csv; give a folder `lamarckctl export` wrote "
                    f"(it needs {', '.join(REQUIRED_TABLES)})"
                )
            continue
        tables[name] = _read_table(path, name)
    check_manifest(folder, [f"{name}.csv" for name in tables])
    if len(tables["experiment"]) != 1:
        raise ConfigError(
            f"{folder / 'experiment.csv'} holds {len(tables['experiment'])} experiments; an "
            "export folder holds exactly one"
        )
    return Export(folder, tables)


def _read_table(path: Path, name: str) -> list[dict[str, str]]:
    """One table's rows, as text; a file cut short (a row with fewer or more fields than the
    header, or no line end after the last row: an export killed while writing) is refused."""
    if path.stat().st_size:
        with path.open("rb") as raw:
            raw.seek(-1, 2)
            if raw.read(1) != b"\n":
                raise ConfigError(
                    f"{path} ends in the middle of a row: the file is cut short; export again"
                )
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            if reader.fieldnames is None:
                raise ConfigError(f"{path} is empty (not even a header row); export again")
            have = set(reader.fieldnames)
            want = {c.name for c in Base.metadata.tables[name].columns}
            missing = sorted(want - have - _NULLED.get(name, set()))
            if missing:
                raise ConfigError(
                    f"{path} has no column {missing[0]!r}: it was exported by an older "
                    "lamarckctl; upgrade that store (`lamarckctl db upgrade`) and export again"
                )
            rows = []
            for row in reader:
                if None in row or None in row.values():
                    raise ConfigError(
                        f"{path}, line {reader.line_num}: not the {len(have)} fields of the "
                        "header: the file is damaged or cut short; export again"
                    )
                rows.append(row)
    except (csv.Error, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path} is not a CSV file `lamarckctl export` wrote: {exc}") from None
    return rows


def _converter(table: Table, column: str) -> Any:
    """The function that turns an exported field (text) back into the column's value."""
    kind = table.c[column].type
    if isinstance(kind, JSON):
        return json.loads
    if isinstance(kind, Boolean):
        return _boolean
    if isinstance(kind, DateTime):
        return _time
    if isinstance(kind, Float):
        return float
    if isinstance(kind, Integer):
        return int
    return str


def _boolean(text: str) -> bool:
    if text in ("True", "true", "1"):
        return True
    if text in ("False", "false", "0"):
        return False
    raise ValueError(f"not a boolean: {text!r}")


def _time(text: str) -> datetime:
    """An exported time (ISO 8601, UTC with its offset) as the store keeps it: naive UTC."""
    value = datetime.fromisoformat(text)
    return value.astimezone(UTC).replace(tzinfo=None) if value.tzinfo else value


def _typed(table: Table, rows: list[dict[str, str]], path: Path) -> list[dict[str, Any]]:
    """The rows with each field converted to its column's type ("" is NULL); extra columns
    (the export's condition columns) are dropped."""
    columns = [c.name for c in table.columns if rows and c.name in rows[0]]
    convert = {c: _converter(table, c) for c in columns}
    out = []
    for n, row in enumerate(rows, start=2):  # line 1 is the header
        typed: dict[str, Any] = {}
        for c in columns:
            text = row[c]
            try:
                typed[c] = None if text == "" else convert[c](text)
            except ValueError:
                raise ConfigError(
                    f"{path}, line {n}: column {c!r} holds {text!r}, which is not a "
                    f"{table.c[c].type}"
                ) from None
        out.append(typed)
    return out


def _next_id(s: Session, table: Table) -> int:
    return int(s.scalar(select(func.max(table.c.id))) or 0) + 1


def _new_ids(s: Session, table: Table, rows: Sequence[dict[str, Any]]) -> dict[int, int]:
    """Each exported row's id → its id in this store: the next free ids, in the export's order."""
    first = _next_id(s, table)
    return {r["id"]: first + n for n, r in enumerate(rows)}


class ImportMixin(StoreBase):
    """:meth:`import_exports`: export folders read back into this store."""

    def import_exports(
        self, folders: Sequence[Path | Export], *, finished_only: bool = False
    ) -> list[ImportResult]:
        """Import every folder, in one transaction (all of them, or nothing on an error).

        Args:
            folders: folders ``lamarckctl export`` wrote (CSV), one experiment each, or
                their :func:`read_export`.
            finished_only: leave out runs that are not done instead of refusing the import.

        Raises:
            ConfigError: a folder that is not an export, a value that does not fit its column,
                an experiment of the same name with another config, an unfinished run (without
                ``finished_only``), or a run the experiment already has.
        """
        exports = [f if isinstance(f, Export) else read_export(Path(f)) for f in folders]
        results = []
        with self._write() as s:
            for export in exports:
                results.append(self._import_one(s, export, finished_only))
        return results

    def _import_one(self, s: Session, export: Export, finished_only: bool) -> ImportResult:
        meta = Base.metadata.tables
        where = export.folder
        (exp,) = _typed(meta["experiment"], export.tables["experiment"], where / "experiment.csv")
        runs = _typed(meta["run"], export.tables["run"], where / "run.csv")
        unfinished = [r for r in runs if r["status"] != RunStatus.DONE.value]
        if unfinished and not finished_only:
            r = unfinished[0]
            raise ConfigError(
                f"{where}: run {r['id']} ({_condition(r)}) is {r['status']}, and only finished "
                "runs can be imported (they have no CMA states to go on from); finish it in its "
                "store and export again, or pass --finished-only to leave it out"
            )
        runs = [r for r in runs if r["status"] == RunStatus.DONE.value]
        # Rows of a left-out run are left out with it; a row that refers to a run, worker or
        # individual the export does not have is a damaged export, never dropped quietly.
        left_runs = {r["id"] for r in unfinished}
        left_inds: set[int] = set()

        rows: dict[str, int] = {}
        existing = s.execute(select(Experiment).where(Experiment.name == exp["name"])).scalar()
        created = existing is None
        if existing is not None:
            if existing.config != exp["config"]:
                raise ConfigError(
                    f"{where}: this store's experiment {exp['name']!r} (id {existing.id}) has "
                    f"another config ({_first_difference(existing.config, exp['config'])}); "
                    "import into another store"
                )
            experiment_id = existing.id
            have = {
                (r.inheritance, bool(r.novelty), r.seed)
                for r in s.execute(select(Run).where(Run.experiment_id == experiment_id)).scalars()
            }
            for r in runs:
                if (r["inheritance"], bool(r["novelty"]), r["seed"]) in have:
                    raise ConfigError(
                        f"{where}: experiment {exp['name']!r} already has a run of "
                        f"{_condition(r)}; a run imported twice would count twice"
                    )
        else:
            experiment_id = _next_id(s, meta["experiment"])
            s.execute(meta["experiment"].insert(), [{**exp, "id": experiment_id}])

        if "experiment_tag" in export.tables:
            # Tags join the experiment's own: an experiment made of a split campaign's parts
            # holds every part's tags once.
            table = meta["experiment_tag"]
            tag_file = where / "experiment_tag.csv"
            typed_tags = _typed(table, export.tables["experiment_tag"], tag_file)
            _check_tags(typed_tags, tag_file, "experiment_id")
            for t in typed_tags:
                if t["experiment_id"] != exp["id"]:
                    raise ConfigError(
                        f"{tag_file}: a row refers to experiment "
                        f"{t['experiment_id']}, which experiment.csv is not: the export is "
                        "damaged; export again"
                    )
            have_tags = set(
                s.scalars(select(table.c.tag).where(table.c.experiment_id == experiment_id))
            )
            new_tags = sorted({t["tag"] for t in typed_tags} - have_tags)
            if new_tags:
                s.execute(
                    table.insert(), [{"experiment_id": experiment_id, "tag": t} for t in new_tags]
                )
            rows["experiment_tag"] = len(new_tags)

        # The folder and its parent (seed-3/replication): the experiment's folder alone is the
        # same for every part of a split campaign.
        source = f"{where.parent.name}/{where.name}" if where.parent.name else where.name
        run_ids = _new_ids(s, meta["run"], runs)
        if runs:
            s.execute(
                meta["run"].insert(),
                [
                    {
                        **r,
                        "id": run_ids[r["id"]],
                        "experiment_id": experiment_id,
                        "message": f"{IMPORTED} (run {r['id']} of {source}): analysis only, "
                        "no CMA states or controllers",
                    }
                    for r in runs
                ],
            )
        rows["run"] = len(runs)

        if "fingerprint" in export.tables:
            table = meta["fingerprint"]
            have_keys = set(s.scalars(select(table.c.key)))
            prints = _typed(table, export.tables["fingerprint"], where / "fingerprint.csv")
            new_prints = [f for f in prints if f["key"] not in have_keys]
            if new_prints:
                s.execute(table.insert(), new_prints)
            rows["fingerprint"] = len(new_prints)
        worker_ids: dict[int, int] = {}
        if "worker" in export.tables:
            table = meta["worker"]
            workers = _owned_by(
                _typed(table, export.tables["worker"], where / "worker.csv"),
                "run_id", run_ids, left_runs, where / "worker.csv", "run",
            )  # fmt: skip
            worker_ids = _new_ids(s, table, workers)
            if workers:
                s.execute(
                    table.insert(),
                    [
                        {**w, "id": worker_ids[w["id"]], "run_id": run_ids[w["run_id"]]}
                        for w in workers
                    ],
                )
            rows["worker"] = len(workers)

        table = meta["individual"]
        typed_inds = _typed(table, export.tables["individual"], where / "individual.csv")
        left_inds = {i["id"] for i in typed_inds if i["run_id"] in left_runs}
        individuals = _owned_by(
            typed_inds, "run_id", run_ids, left_runs, where / "individual.csv", "run"
        )
        if "worker" in export.tables:
            for i in individuals:
                if i.get("worker_id") is not None and i["worker_id"] not in worker_ids:
                    raise ConfigError(
                        f"{where / 'individual.csv'}: individual {i['id']} was learned by "
                        f"worker {i['worker_id']}, which worker.csv does not have: the export "
                        "is damaged; export again"
                    )
        ind_ids = _new_ids(s, table, individuals)
        if individuals:
            s.execute(
                table.insert(),
                [
                    {
                        **i,
                        "id": ind_ids[i["id"]],
                        "run_id": run_ids[i["run_id"]],
                        "worker_id": worker_ids.get(i.get("worker_id")),  # type: ignore[arg-type]
                    }
                    for i in individuals
                ],
            )
        rows["individual"] = len(individuals)

        # The rest refer to runs and individuals only; their own keys are those references.
        mapped = {"run_id": run_ids, "individual_id": ind_ids, "child_id": ind_ids}
        mapped["parent_id"] = ind_ids
        for name in ("parent_link", "population", "archive", "learning_curve", "run_tag"):
            if name not in export.tables:
                continue
            table = meta[name]
            keys = [c for c in mapped if c in table.c]
            typed = _typed(table, export.tables[name], where / f"{name}.csv")
            left = {"run_id": left_runs, "individual_id": left_inds, "child_id": left_inds}
            left["parent_id"] = left_inds
            if name == "run_tag":
                _check_tags(typed, where / "run_tag.csv", "run_id")
            kept = [t for t in typed if not any(t[k] in left[k] for k in keys)]
            for t in kept:
                for k in keys:
                    if t[k] not in mapped[k]:
                        what = "run" if k == "run_id" else "individual"
                        raise ConfigError(
                            f"{where / f'{name}.csv'}: a row refers to {what} {t[k]} "
                            f"({k}), which {what}.csv does not have: the export is damaged; "
                            "export again"
                        )
            if kept:
                s.execute(
                    table.insert(), [{**t, **{k: mapped[k][t[k]] for k in keys}} for t in kept]
                )
            rows[name] = len(kept)
        return ImportResult(
            folder=str(where),
            experiment=exp["name"],
            experiment_id=experiment_id,
            created=created,
            runs=tuple(run_ids[r["id"]] for r in runs),
            left_out=tuple(r["id"] for r in unfinished),
            rows=rows,
        )


def _check_tags(rows: list[dict[str, Any]], path: Path, owner: str) -> None:
    """Refuse a tag ``tag`` would refuse, or one listed twice for the same owner."""
    seen: set[tuple[Any, str]] = set()
    for t in rows:
        try:
            check_tag(t["tag"])
        except ConfigError as exc:
            raise ConfigError(f"{path}: {exc}") from None
        if (t[owner], t["tag"]) in seen:
            raise ConfigError(
                f"{path}: tag {t['tag']!r} is listed twice for {owner} {t[owner]}: the export "
                "is damaged; export again"
            )
        seen.add((t[owner], t["tag"]))


def _owned_by(
    rows: list[dict[str, Any]],
    key: str,
    kept: dict[int, int],
    left: set[int],
    path: Path,
    owner: str,
) -> list[dict[str, Any]]:
    """The rows whose ``key`` is a kept owner; a left-out owner's rows are left out, and a row
    whose owner the export does not have refuses the import."""
    out = []
    for row in rows:
        if row[key] in kept:
            out.append(row)
        elif row[key] not in left:
            raise ConfigError(
                f"{path}: a row refers to {owner} {row[key]} ({key}), which {owner}.csv does "
                "not have: the export is damaged; export again"
            )
    return out


def _first_difference(a: dict[str, Any], b: dict[str, Any]) -> str:
    """The first key in which two stored configs differ, as ``key: A here, B in the export``."""
    from lamarckctl.config import config_differences

    try:
        rows = config_differences(a, b)
    except Exception:  # a config today's rules cannot read: say no more than that they differ
        return "they differ"
    if not rows:
        return "they read alike but are written differently: keys at their defaults"
    key, here, there = rows[0]
    more = f", and {len(rows) - 1} more" if len(rows) > 1 else ""
    return f"{key}: {here!r} here, {there!r} in the export{more}"


def _condition(run: dict[str, Any]) -> str:
    objective = "novelty" if run["novelty"] else "no-novelty"
    return f"{run['inheritance']},{objective} seed {run['seed']}"
