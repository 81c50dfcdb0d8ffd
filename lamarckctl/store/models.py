"""The store's tables as SQLAlchemy 2 models. Private: rows never leave :mod:`lamarckctl.store`.

Table and column names are a public interface (users query them with ``lamarckctl query``), so
they are plain words and documented in ``docs/store.md``. The migrations in ``migrations/`` are
the authority on the schema; a test checks these models match the head revision exactly.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import (
    JSON,
    Boolean,
    CheckConstraint,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column
from sqlalchemy.sql.expression import false

from lamarckctl.conditions import INHERITANCES

__all__ = [
    "Base",
    "Experiment",
    "Run",
    "Individual",
    "ParentLink",
    "Population",
    "Archive",
    "CmaStateRow",
    "LearningCurvePoint",
    "BestParams",
    "FingerprintRow",
    "Worker",
    "ExperimentTag",
    "RunTag",
    "TAG_LENGTH",
]

# Explicit constraint names keep batch migrations on SQLite (table copy) deterministic.
NAMING = {
    "ix": "ix_%(table_name)s_%(column_0_N_name)s",
    "uq": "uq_%(table_name)s_%(column_0_N_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}


#: The longest tag of an experiment or a run, in characters (revision 0007).
TAG_LENGTH = 100

#: ``run.inheritance``: its width and the values it takes (revision 0005 widened both).
INHERITANCE_LENGTH = 16
INHERITANCE_CHECK = f"inheritance IN ({', '.join(repr(i) for i in INHERITANCES)})"
assert max(len(i) for i in INHERITANCES) <= INHERITANCE_LENGTH


class Base(DeclarativeBase):
    metadata = MetaData(naming_convention=NAMING)


class Experiment(Base):
    __tablename__ = "experiment"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(200), unique=True)
    config: Mapped[dict[str, Any]] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(DateTime)
    lamarckctl_version: Mapped[str | None] = mapped_column(String(40))
    mujoco_version: Mapped[str | None] = mapped_column(String(40))
    cmaes_version: Mapped[str | None] = mapped_column(String(40))
    numpy_version: Mapped[str | None] = mapped_column(String(40))
    python_version: Mapped[str | None] = mapped_column(String(40))
    note: Mapped[str | None] = mapped_column(Text)


class Run(Base):
    __tablename__ = "run"
    __table_args__ = (
        UniqueConstraint("experiment_id", "inheritance", "novelty", "seed"),
        CheckConstraint(INHERITANCE_CHECK, name="inheritance"),
        CheckConstraint(
            "status IN ('created', 'running', 'interrupted', 'done', 'failed')", name="status"
        ),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    experiment_id: Mapped[int] = mapped_column(ForeignKey("experiment.id"))
    inheritance: Mapped[str] = mapped_column(String(INHERITANCE_LENGTH))
    novelty: Mapped[bool] = mapped_column(Boolean)
    seed: Mapped[int] = mapped_column(Integer)
    status: Mapped[str] = mapped_column(String(12))
    current_generation: Mapped[int | None] = mapped_column(Integer)
    created_at: Mapped[datetime] = mapped_column(DateTime)
    started_at: Mapped[datetime | None] = mapped_column(DateTime)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime)
    driver_host: Mapped[str | None] = mapped_column(String(255))
    driver_pid: Mapped[int | None] = mapped_column(Integer)
    heartbeat_at: Mapped[datetime | None] = mapped_column(DateTime)
    message: Mapped[str | None] = mapped_column(Text)
    # Revision 0006: the run's arithmetic (a fingerprint key; plain column, see the migration).
    fingerprint: Mapped[str | None] = mapped_column(String(16))
    arithmetic_mixed: Mapped[bool] = mapped_column(Boolean, server_default=false())
    note: Mapped[str | None] = mapped_column(Text)
    # Set when the run was extended past its experiment's evolution.generations (0007).
    generations: Mapped[int | None] = mapped_column(Integer)


class Individual(Base):
    __tablename__ = "individual"
    __table_args__ = (
        UniqueConstraint("run_id", "birth_generation", "slot"),
        CheckConstraint("origin IN ('init', 'mutation', 'crossover')", name="origin"),
        CheckConstraint("status IN ('ok', 'nonviable', 'failed')", name="status"),
        Index("ix_individual_genotype_hash", "genotype_hash"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("run.id"))
    birth_generation: Mapped[int] = mapped_column(Integer)
    slot: Mapped[int] = mapped_column(Integer)
    origin: Mapped[str] = mapped_column(String(10))
    genotype: Mapped[str] = mapped_column(Text)
    genotype_hash: Mapped[str] = mapped_column(String(64))
    n_modules: Mapped[int] = mapped_column(Integer)
    n_hinges: Mapped[int] = mapped_column(Integer)
    n_params: Mapped[int] = mapped_column(Integer)
    branching: Mapped[float] = mapped_column(Float)
    limbs: Mapped[float] = mapped_column(Float)
    length_of_limbs: Mapped[float] = mapped_column(Float)
    coverage: Mapped[float] = mapped_column(Float)
    joints: Mapped[float] = mapped_column(Float)
    proportion: Mapped[float] = mapped_column(Float)
    symmetry: Mapped[float] = mapped_column(Float)
    size: Mapped[float] = mapped_column(Float)
    viable: Mapped[bool] = mapped_column(Boolean)
    status: Mapped[str] = mapped_column(String(10))
    reason: Mapped[str | None] = mapped_column(Text)
    initial_fitness: Mapped[float | None] = mapped_column(Float)
    fitness: Mapped[float | None] = mapped_column(Float)
    contacts: Mapped[int | None] = mapped_column(Integer)
    height_penalty: Mapped[float | None] = mapped_column(Float)
    wall_s: Mapped[float | None] = mapped_column(Float)
    created_at: Mapped[datetime] = mapped_column(DateTime)
    # Revision 0006: the worker that learned it (plain column, see the migration).
    worker_id: Mapped[int | None] = mapped_column(Integer)


class ParentLink(Base):
    __tablename__ = "parent_link"
    __table_args__ = (
        CheckConstraint("role IN ('mutation', 'crossover_a', 'crossover_b')", name="role"),
        Index("ix_parent_link_parent_id", "parent_id"),
    )

    # Keyed by role, not parent: tournaments draw with replacement, so a crossover can have the
    # same individual as parent A and parent B.
    child_id: Mapped[int] = mapped_column(ForeignKey("individual.id"), primary_key=True)
    role: Mapped[str] = mapped_column(String(12), primary_key=True)
    parent_id: Mapped[int] = mapped_column(ForeignKey("individual.id"))
    donor: Mapped[bool] = mapped_column(Boolean)
    tree_edit_distance: Mapped[int | None] = mapped_column(Integer)
    descriptor_distance: Mapped[float | None] = mapped_column(Float)


class Population(Base):
    __tablename__ = "population"
    __table_args__ = (
        UniqueConstraint("run_id", "generation", "rank"),
        Index("ix_population_individual_id", "individual_id"),
    )

    run_id: Mapped[int] = mapped_column(ForeignKey("run.id"), primary_key=True)
    generation: Mapped[int] = mapped_column(Integer, primary_key=True)
    individual_id: Mapped[int] = mapped_column(ForeignKey("individual.id"), primary_key=True)
    rank: Mapped[int] = mapped_column(Integer)
    novelty: Mapped[float | None] = mapped_column(Float)
    combined_fitness: Mapped[float | None] = mapped_column(Float)


class Archive(Base):
    __tablename__ = "archive"

    run_id: Mapped[int] = mapped_column(ForeignKey("run.id"), primary_key=True)
    individual_id: Mapped[int] = mapped_column(ForeignKey("individual.id"), primary_key=True)
    generation: Mapped[int] = mapped_column(Integer)


class CmaStateRow(Base):
    __tablename__ = "cma_state"
    __table_args__ = (CheckConstraint("phase IN ('start', 'final')", name="phase"),)

    individual_id: Mapped[int] = mapped_column(ForeignKey("individual.id"), primary_key=True)
    phase: Mapped[str] = mapped_column(String(5), primary_key=True)
    dim: Mapped[int] = mapped_column(Integer)
    sigma: Mapped[float] = mapped_column(Float)
    generation: Mapped[int] = mapped_column(Integer)
    dtype: Mapped[str] = mapped_column(String(8))
    mean: Mapped[bytes] = mapped_column(LargeBinary)
    p_sigma: Mapped[bytes] = mapped_column(LargeBinary)
    p_c: Mapped[bytes] = mapped_column(LargeBinary)
    cov_codec: Mapped[str] = mapped_column(String(24))
    cov: Mapped[bytes | None] = mapped_column(LargeBinary)
    cov_bytes: Mapped[int] = mapped_column(Integer)
    cov_error: Mapped[float | None] = mapped_column(Float)
    rng_state: Mapped[dict[str, Any] | None] = mapped_column(JSON)


class LearningCurvePoint(Base):
    __tablename__ = "learning_curve"

    individual_id: Mapped[int] = mapped_column(ForeignKey("individual.id"), primary_key=True)
    generation: Mapped[int] = mapped_column(Integer, primary_key=True)
    best: Mapped[float | None] = mapped_column(Float)
    mean: Mapped[float | None] = mapped_column(Float)


class BestParams(Base):
    __tablename__ = "best_params"

    individual_id: Mapped[int] = mapped_column(ForeignKey("individual.id"), primary_key=True)
    n_params: Mapped[int] = mapped_column(Integer)
    dtype: Mapped[str] = mapped_column(String(8))
    params: Mapped[bytes] = mapped_column(LargeBinary)


class FingerprintRow(Base):
    """One floating-point arithmetic (:mod:`lamarckctl.arithmetic`), revision 0006."""

    __tablename__ = "fingerprint"

    key: Mapped[str] = mapped_column(String(16), primary_key=True)
    summary: Mapped[str] = mapped_column(String(300))
    payload: Mapped[dict[str, Any]] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(DateTime)


class Worker(Base):
    """A driver session or worker, with its arithmetic, that took part in a run (0006)."""

    __tablename__ = "worker"
    __table_args__ = (
        UniqueConstraint("run_id", "fingerprint", "host", "kind"),
        CheckConstraint("kind IN ('driver', 'worker')", name="kind"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("run.id"))
    fingerprint: Mapped[str] = mapped_column(ForeignKey("fingerprint.key"))
    host: Mapped[str] = mapped_column(String(255))
    kind: Mapped[str] = mapped_column(String(8))
    first_at: Mapped[datetime] = mapped_column(DateTime)


class ExperimentTag(Base):
    __tablename__ = "experiment_tag"
    __table_args__ = (Index("ix_experiment_tag_tag", "tag"),)

    experiment_id: Mapped[int] = mapped_column(ForeignKey("experiment.id"), primary_key=True)
    tag: Mapped[str] = mapped_column(String(TAG_LENGTH), primary_key=True)


class RunTag(Base):
    __tablename__ = "run_tag"
    __table_args__ = (Index("ix_run_tag_tag", "tag"),)

    run_id: Mapped[int] = mapped_column(ForeignKey("run.id"), primary_key=True)
    tag: Mapped[str] = mapped_column(String(TAG_LENGTH), primary_key=True)
