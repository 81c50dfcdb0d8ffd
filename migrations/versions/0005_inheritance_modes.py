"""The inheritance modes beyond the paper: ``run.inheritance`` widened, their config written out.

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-15

``run.inheritance`` may from now on also be ``lamarck-mean``, ``lamarck-best``,
``lamarck-gated`` or ``lamarck-scaled`` (docs/inheritance.md): the column grows from 10 to 16
characters and its CHECK constraint lists the new values. SQLite cannot alter either in place,
so the ``run`` table is copied (batch mode) from its full definition, written out here rather
than reflected, so every store gets the same table whatever its SQLite version reflects. The
rows, their ids and every other constraint stay as they were; no view reads ``run``, so none
needs rebuilding.

The modes' parameters (``inheritance.threshold``, ``inheritance.scale``) are written into every
stored config that lacks them, with the defaults they were introduced with, so an experiment
made before this revision keeps one meaning for a mode run added to it later.

Downgrading restores the old column and constraint; it fails while a run of a new mode exists
(delete those runs first) and leaves the written-out config keys alone.
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0005"
down_revision = "0004"
branch_labels = None
depends_on = None

_OLD = ("darwin", "lamarck")
_NEW = ("darwin", "lamarck", "lamarck-mean", "lamarck-best", "lamarck-gated", "lamarck-scaled")
# The defaults of the [inheritance] keys when they were introduced (lamarckctl.config).
_THRESHOLD = 0.3
_SCALE = 0.43


def _run_table(values: tuple[str, ...], width: int) -> sa.Table:
    """The ``run`` table of revision 0001 (names as stored), with ``inheritance`` as given."""
    listed = ", ".join(f"'{v}'" for v in values)
    return sa.Table(
        "run",
        sa.MetaData(),
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("experiment_id", sa.Integer(), nullable=False),
        sa.Column("inheritance", sa.String(width), nullable=False),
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
        sa.ForeignKeyConstraint(
            ["experiment_id"], ["experiment.id"], name="fk_run_experiment_id_experiment"
        ),
        sa.UniqueConstraint(
            "experiment_id",
            "inheritance",
            "novelty",
            "seed",
            name="uq_run_experiment_id_inheritance_novelty_seed",
        ),
        # Revision 0001's naming convention doubled the prefix of these two names.
        sa.CheckConstraint(f"inheritance IN ({listed})", name="ck_run_ck_run_inheritance"),
        sa.CheckConstraint(
            "status IN ('created', 'running', 'interrupted', 'done', 'failed')",
            name="ck_run_ck_run_status",
        ),
    )


def _copy_run(values: tuple[str, ...], width: int) -> None:
    # copy_from is the definition the copy is made with: the same columns, so every row is
    # copied as it is (INSERT ... SELECT by column name), into the table as defined here.
    with op.batch_alter_table("run", copy_from=_run_table(values, width), recreate="always"):
        pass


def upgrade() -> None:
    _copy_run(_NEW, 16)
    op.execute(
        "UPDATE experiment SET config = json_set(config, '$.inheritance', "
        f"json_object('threshold', {_THRESHOLD!r}, 'scale', {_SCALE!r})) "
        "WHERE json_type(config, '$.inheritance') IS NULL"
    )


def downgrade() -> None:
    _copy_run(_OLD, 10)
