"""Initial schema: experiments, runs, individuals and everything an individual leaves behind.

Revision ID: 0001
Revises:
Create Date: 2025-01-06
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def _fk(column: str, table: str, source: str) -> sa.ForeignKeyConstraint:
    return sa.ForeignKeyConstraint([column], [f"{table}.id"], name=f"fk_{source}_{column}_{table}")


def upgrade() -> None:
    op.create_table(
        "experiment",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("config", sa.JSON(), nullable=False),
        sa.Column("created_at", sa.DateTime(), nullable=False),
        sa.Column("lamarckctl_version", sa.String(40), nullable=True),
        sa.Column("mujoco_version", sa.String(40), nullable=True),
        sa.Column("cmaes_version", sa.String(40), nullable=True),
        sa.Column("numpy_version", sa.String(40), nullable=True),
        sa.Column("python_version", sa.String(40), nullable=True),
        sa.PrimaryKeyConstraint("id", name="pk_experiment"),
        sa.UniqueConstraint("name", name="uq_experiment_name"),
    )
    op.create_table(
        "run",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("experiment_id", sa.Integer(), nullable=False),
        sa.Column("inheritance", sa.String(10), nullable=False),
        sa.Column("novelty", sa.Boolean(), nullable=False),
        sa.Column("seed", sa.Integer(), nullable=False),
        sa.Column("status", sa.String(12), nullable=False),
        sa.Column("current_generation", sa.Integer(), nullable=True),
        sa.Column("created_at", sa.DateTime(), nullable=False),
        sa.Column("started_at", sa.DateTime(), nullable=True),
        sa.Column("finished_at", sa.DateTime(), nullable=True),
        sa.Column("driver_host", sa.String(255), nullable=True),
        sa.Column("driver_pid", sa.Integer(), nullable=True),
        sa.Column("heartbeat_at", sa.DateTime(), nullable=True),
        sa.Column("message", sa.Text(), nullable=True),
        sa.PrimaryKeyConstraint("id", name="pk_run"),
        _fk("experiment_id", "experiment", "run"),
        sa.UniqueConstraint(
            "experiment_id",
            "inheritance",
            "novelty",
            "seed",
            name="uq_run_experiment_id_inheritance_novelty_seed",
        ),
        sa.CheckConstraint("inheritance IN ('darwin', 'lamarck')", name="ck_run_inheritance"),
        sa.CheckConstraint(
            "status IN ('created', 'running', 'interrupted', 'done', 'failed')",
            name="ck_run_status",
        ),
    )
    op.create_table(
        "individual",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("run_id", sa.Integer(), nullable=False),
        sa.Column("birth_generation", sa.Integer(), nullable=False),
        sa.Column("slot", sa.Integer(), nullable=False),
        sa.Column("origin", sa.String(10), nullable=False),
        sa.Column("genotype", sa.Text(), nullable=False),
        sa.Column("genotype_hash", sa.String(64), nullable=False),
        sa.Column("n_modules", sa.Integer(), nullable=False),
        sa.Column("n_hinges", sa.Integer(), nullable=False),
        sa.Column("n_params", sa.Integer(), nullable=False),
        sa.Column("branching", sa.Float(), nullable=False),
        sa.Column("limbs", sa.Float(), nullable=False),
        sa.Column("length_of_limbs", sa.Float(), nullable=False),
        sa.Column("coverage", sa.Float(), nullable=False),
        sa.Column("joints", sa.Float(), nullable=False),
        sa.Column("proportion", sa.Float(), nullable=False),
        sa.Column("symmetry", sa.Float(), nullable=False),
        sa.Column("size", sa.Float(), nullable=False),
        sa.Column("viable", sa.Boolean(), nullable=False),
        sa.Column("status", sa.String(10), nullable=False),
        sa.Column("reason", sa.Text(), nullable=True),
        sa.Column("initial_fitness", sa.Float(), nullable=True),
        sa.Column("fitness", sa.Float(), nullable=True),
        sa.Column("contacts", sa.Integer(), nullable=True),
        sa.Column("height_penalty", sa.Float(), nullable=True),
        sa.Column("wall_s", sa.Float(), nullable=True),
        sa.Column("created_at", sa.DateTime(), nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_individual"),
        _fk("run_id", "run", "individual"),
        sa.UniqueConstraint(
            "run_id", "birth_generation", "slot", name="uq_individual_run_id_birth_generation_slot"
        ),
        sa.CheckConstraint(
            "origin IN ('init', 'mutation', 'crossover')", name="ck_individual_origin"
        ),
        sa.CheckConstraint("status IN ('ok', 'nonviable', 'failed')", name="ck_individual_status"),
    )
    op.create_table(
        "parent_link",
        sa.Column("child_id", sa.Integer(), nullable=False),
        sa.Column("role", sa.String(12), nullable=False),
        sa.Column("parent_id", sa.Integer(), nullable=False),
        sa.Column("donor", sa.Boolean(), nullable=False),
        sa.Column("tree_edit_distance", sa.Integer(), nullable=True),
        sa.Column("descriptor_distance", sa.Float(), nullable=True),
        sa.PrimaryKeyConstraint("child_id", "role", name="pk_parent_link"),
        _fk("child_id", "individual", "parent_link"),
        _fk("parent_id", "individual", "parent_link"),
        sa.CheckConstraint(
            "role IN ('mutation', 'crossover_a', 'crossover_b')", name="ck_parent_link_role"
        ),
    )
    op.create_table(
        "population",
        sa.Column("run_id", sa.Integer(), nullable=False),
        sa.Column("generation", sa.Integer(), nullable=False),
        sa.Column("individual_id", sa.Integer(), nullable=False),
        sa.Column("rank", sa.Integer(), nullable=False),
        sa.Column("novelty", sa.Float(), nullable=True),
        sa.Column("combined_fitness", sa.Float(), nullable=True),
        sa.PrimaryKeyConstraint("run_id", "generation", "individual_id", name="pk_population"),
        _fk("run_id", "run", "population"),
        _fk("individual_id", "individual", "population"),
        sa.UniqueConstraint(
            "run_id", "generation", "rank", name="uq_population_run_id_generation_rank"
        ),
    )
    op.create_table(
        "archive",
        sa.Column("run_id", sa.Integer(), nullable=False),
        sa.Column("individual_id", sa.Integer(), nullable=False),
        sa.Column("generation", sa.Integer(), nullable=False),
        sa.PrimaryKeyConstraint("run_id", "individual_id", name="pk_archive"),
        _fk("run_id", "run", "archive"),
        _fk("individual_id", "individual", "archive"),
    )
    op.create_table(
        "cma_state",
        sa.Column("individual_id", sa.Integer(), nullable=False),
        sa.Column("phase", sa.String(5), nullable=False),
        sa.Column("dim", sa.Integer(), nullable=False),
        sa.Column("sigma", sa.Float(), nullable=False),
        sa.Column("generation", sa.Integer(), nullable=False),
        sa.Column("dtype", sa.String(8), nullable=False),
        sa.Column("mean", sa.LargeBinary(), nullable=False),
        sa.Column("p_sigma", sa.LargeBinary(), nullable=False),
        sa.Column("p_c", sa.LargeBinary(), nullable=False),
        sa.Column("cov_codec", sa.String(24), nullable=False),
        sa.Column("cov", sa.LargeBinary(), nullable=True),
        sa.Column("cov_bytes", sa.Integer(), nullable=False),
        sa.Column("rng_state", sa.JSON(), nullable=True),
        sa.PrimaryKeyConstraint("individual_id", "phase", name="pk_cma_state"),
        _fk("individual_id", "individual", "cma_state"),
        sa.CheckConstraint("phase IN ('start', 'final')", name="ck_cma_state_phase"),
    )
    op.create_table(
        "learning_curve",
        sa.Column("individual_id", sa.Integer(), nullable=False),
        sa.Column("generation", sa.Integer(), nullable=False),
        sa.Column("best", sa.Float(), nullable=True),
        sa.Column("mean", sa.Float(), nullable=True),
        sa.PrimaryKeyConstraint("individual_id", "generation", name="pk_learning_curve"),
        _fk("individual_id", "individual", "learning_curve"),
    )
    op.create_table(
        "best_params",
        sa.Column("individual_id", sa.Integer(), nullable=False),
        sa.Column("n_params", sa.Integer(), nullable=False),
        sa.Column("dtype", sa.String(8), nullable=False),
        sa.Column("params", sa.LargeBinary(), nullable=False),
        sa.PrimaryKeyConstraint("individual_id", name="pk_best_params"),
        _fk("individual_id", "individual", "best_params"),
    )


def downgrade() -> None:
    for table in (
        "best_params",
        "learning_curve",
        "cma_state",
        "archive",
        "population",
        "parent_link",
        "individual",
        "run",
        "experiment",
    ):
        op.drop_table(table)
