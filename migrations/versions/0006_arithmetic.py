"""The arithmetic a run was computed with: fingerprints, the workers that learned, the mix.

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-21

A lifetime's bits depend on the machine's floating-point arithmetic (docs/reproducing.md), so
the store now records it:

- ``fingerprint``: one row per arithmetic seen (its key, a one-line summary, the whole
  fingerprint as JSON: kernels, versions, the probe's bits);
- ``worker``: one row per (run, fingerprint, host, kind) that took part: the driver of a session
  (``kind = 'driver'``) or a worker that learned a lifetime (``'worker'``);
- ``run.fingerprint``: the run's arithmetic, set when a driver first holds it;
  ``run.arithmetic_mixed``: a resume or worker of another arithmetic was let in on purpose;
- ``individual.worker_id``: the worker that learned it (NULL for non-viable bodies).

Runs and individuals stored before this revision have no record (NULL): their arithmetic is
unknown. The added columns are plain (SQLite cannot add a foreign key to an existing table
without copying it); the new tables have theirs. Downgrading drops all of it.
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0006"
down_revision = "0005"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "fingerprint",
        sa.Column("key", sa.String(16), nullable=False),
        sa.Column("summary", sa.String(300), nullable=False),
        sa.Column("payload", sa.JSON(), nullable=False),
        sa.Column("created_at", sa.DateTime(), nullable=False),
        sa.PrimaryKeyConstraint("key", name="pk_fingerprint"),
    )
    op.create_table(
        "worker",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("run_id", sa.Integer(), nullable=False),
        sa.Column("fingerprint", sa.String(16), nullable=False),
        sa.Column("host", sa.String(255), nullable=False),
        sa.Column("kind", sa.String(8), nullable=False),
        sa.Column("first_at", sa.DateTime(), nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_worker"),
        sa.ForeignKeyConstraint(["run_id"], ["run.id"], name="fk_worker_run_id_run"),
        sa.ForeignKeyConstraint(
            ["fingerprint"], ["fingerprint.key"], name="fk_worker_fingerprint_fingerprint"
        ),
        sa.UniqueConstraint(
            "run_id", "fingerprint", "host", "kind", name="uq_worker_run_id_fingerprint_host_kind"
        ),
        sa.CheckConstraint("kind IN ('driver', 'worker')", name="ck_worker_kind"),
    )
    op.add_column("run", sa.Column("fingerprint", sa.String(16), nullable=True))
    op.add_column(
        "run",
        sa.Column("arithmetic_mixed", sa.Boolean(), nullable=False, server_default=sa.false()),
    )
    op.add_column("individual", sa.Column("worker_id", sa.Integer(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("individual") as batch:
        batch.drop_column("worker_id")
    with op.batch_alter_table("run") as batch:
        batch.drop_column("arithmetic_mixed")
        batch.drop_column("fingerprint")
    op.drop_table("worker")
    op.drop_table("fingerprint")
