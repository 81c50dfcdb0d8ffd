"""Experiments created before the ``evolution.nonviable`` key keep the rule they ran under.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-15

Before this revision a non-viable body's fitness 0 competed in selection as a plain number
(SPEC §12, the paper's literal rule). Configs stored from now on carry ``evolution.nonviable``
("last" by default: non-viable bodies rank below every viable one). This data migration writes
``"zero"`` into every stored config that lacks the key, so an old experiment (and a resumed old
run) keeps meaning exactly what it meant.
"""

from __future__ import annotations

from alembic import op

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None


def upgrade() -> None:
    # SQLite's JSON1 functions; json_set creates the key but not a missing parent object.
    op.execute(
        "UPDATE experiment SET config = json_set(config, '$.evolution', json_object()) "
        "WHERE json_type(config, '$.evolution') IS NULL"
    )
    op.execute(
        "UPDATE experiment SET config = json_set(config, '$.evolution.nonviable', 'zero') "
        "WHERE json_type(config, '$.evolution.nonviable') IS NULL"
    )


def downgrade() -> None:
    op.execute(
        "UPDATE experiment SET config = json_remove(config, '$.evolution.nonviable') "
        "WHERE json_extract(config, '$.evolution.nonviable') = 'zero'"
    )
