"""Tags and notes on experiments and runs, and the generations of a run that was extended.

Revision ID: 0007
Revises: 0006
Create Date: 2026-12-21

- ``experiment.note`` and ``run.note``: free text a researcher keeps with an experiment or a run
  (``lamarckctl experiment note``, ``lamarckctl run note``); NULL when there is none.
- ``experiment_tag`` and ``run_tag``: short labels, one row per (experiment or run, tag), so SQL
  can select by them (``lamarckctl experiment tag``, ``lamarckctl run tag``).
- ``run.generations``: the generations a run is planned for when it was extended past its
  experiment's ``evolution.generations`` (``lamarckctl run extend``); NULL means the
  experiment's. Extending changes nothing a run has already stored (docs/running.md).

Every change adds a nullable column or a new table, so no table is copied and upgrading a
large store is instant; existing rows read as before (no note, no tag, not extended).
Downgrading drops the tables and the columns, and with them every tag, note and extension.

This migration touches nothing an earlier one made but these columns and tables, so it stays
correct whatever revision it follows; only ``down_revision`` names its place in the chain.
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0007"
down_revision = "0006"
branch_labels = None
depends_on = None

#: The longest tag, in characters (lamarckctl.store.records.MAX_TAG_LENGTH).
_TAG_LENGTH = 100


def _tag_table(name: str, owner: str) -> None:
    column = f"{owner}_id"
    op.create_table(
        name,
        sa.Column(column, sa.Integer(), nullable=False),
        sa.Column("tag", sa.String(_TAG_LENGTH), nullable=False),
        sa.PrimaryKeyConstraint(column, "tag", name=f"pk_{name}"),
        sa.ForeignKeyConstraint([column], [f"{owner}.id"], name=f"fk_{name}_{column}_{owner}"),
    )
    op.create_index(f"ix_{name}_tag", name, ["tag"])


def upgrade() -> None:
    op.add_column("experiment", sa.Column("note", sa.Text(), nullable=True))
    op.add_column("run", sa.Column("note", sa.Text(), nullable=True))
    op.add_column("run", sa.Column("generations", sa.Integer(), nullable=True))
    _tag_table("experiment_tag", "experiment")
    _tag_table("run_tag", "run")


def downgrade() -> None:
    for name in ("run_tag", "experiment_tag"):
        op.drop_index(f"ix_{name}_tag", table_name=name)
        op.drop_table(name)
    with op.batch_alter_table("run") as batch:
        batch.drop_column("generations")
        batch.drop_column("note")
    with op.batch_alter_table("experiment") as batch:
        batch.drop_column("note")
