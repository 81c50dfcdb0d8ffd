"""Lineage and per-generation views, and the indices lineage questions need.

Revision ID: 0002
Revises: 0001
Create Date: 2025-01-13

A later migration that rebuilds ``parent_link``, ``population`` or ``individual`` in batch mode
(SQLite copies the table) must drop these views first and create them again afterwards.
"""

from __future__ import annotations

from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None

# Every ancestor of every individual, at its shortest depth (1 = parent). UNION (not UNION ALL)
# stops the walk from repeating a (child, ancestor, depth) reached through two crossover paths.
LINEAGE = """
CREATE VIEW lineage AS
WITH RECURSIVE walk(child, ancestor, depth) AS (
    SELECT child_id, parent_id, 1 FROM parent_link
    UNION
    SELECT walk.child, parent_link.parent_id, walk.depth + 1
    FROM walk JOIN parent_link ON parent_link.child_id = walk.ancestor
)
SELECT child, ancestor, MIN(depth) AS depth
FROM walk
GROUP BY child, ancestor
"""

# SPEC §9: mean/max locomotion fitness of P_g, and the mean donor-child descriptor distance of
# the offspring born in generation g (NULL for generation 0, which has no parents).
GENERATION_STATS = """
CREATE VIEW generation_stats AS
SELECT
    p.run_id AS run_id,
    p.generation AS generation,
    COUNT(*) AS size,
    AVG(i.fitness) AS mean_fitness,
    MAX(i.fitness) AS max_fitness,
    (
        SELECT AVG(l.descriptor_distance)
        FROM individual AS c
        JOIN parent_link AS l ON l.child_id = c.id AND l.donor
        WHERE c.run_id = p.run_id AND c.birth_generation = p.generation
    ) AS mean_parent_distance
FROM population AS p
JOIN individual AS i ON i.id = p.individual_id
GROUP BY p.run_id, p.generation
"""


def upgrade() -> None:
    op.create_index("ix_individual_genotype_hash", "individual", ["genotype_hash"])
    op.create_index("ix_parent_link_parent_id", "parent_link", ["parent_id"])
    op.create_index("ix_population_individual_id", "population", ["individual_id"])
    op.execute(LINEAGE)
    op.execute(GENERATION_STATS)


def downgrade() -> None:
    op.execute("DROP VIEW generation_stats")
    op.execute("DROP VIEW lineage")
    op.drop_index("ix_population_individual_id", table_name="population")
    op.drop_index("ix_parent_link_parent_id", table_name="parent_link")
    op.drop_index("ix_individual_genotype_hash", table_name="individual")
