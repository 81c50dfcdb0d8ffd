"""Compact covariances: the ``cma_state.cov_error`` column and the codecs that come with it.

Revision ID: 0004
Revises: 0003
Create Date: 2025-01-20

From this revision on ``cma_state.cov_codec`` may also be ``identity`` or ``inherited`` (a start
covariance that is rebuilt, not stored), ``lowrank-f32`` (a final covariance as its lifetime's
factored change) or ``triu-q10-zlib`` (10-bit quantised), which earlier lamarckctl versions
cannot read; ``cov_error`` holds the largest element-wise error of each stored covariance,
measured when it was written (NULL for rows written before this revision). Adding a nullable
column does not copy the table, so upgrading a large store is instant. Existing rows keep their
codecs and bytes.

Downgrading drops the column; rows written with the new codecs stay unreadable to the older
version, so downgrade only a store that has none.
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0004"
down_revision = "0003"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.add_column("cma_state", sa.Column("cov_error", sa.Float(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("cma_state") as batch:
        batch.drop_column("cov_error")
