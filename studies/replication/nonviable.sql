-- The share of non-viable individuals per condition and generation of the replication
-- experiment's runs of the paper's inheritances (docs/replication/nonviable.csv): of the bodies born in each generation (the
-- initial population at 0, the offspring after), how many were non-viable (too few hinges,
-- SPEC §1.2: fitness 0, never simulated), and how many non-viable bodies were members of the
-- population P_g that the generation closed with.
WITH born AS (
    SELECT r.inheritance || CASE WHEN r.novelty THEN ',novelty' ELSE ',no-novelty' END
               AS condition,
           i.birth_generation AS generation,
           COUNT(*) AS born,
           SUM(i.status = 'nonviable') AS nonviable_born
    FROM run AS r
    JOIN experiment AS e ON e.id = r.experiment_id
    JOIN individual AS i ON i.run_id = r.id
    WHERE e.name = :experiment AND r.inheritance IN ('darwin', 'lamarck')
    GROUP BY condition, i.birth_generation
),
members AS (
    SELECT r.inheritance || CASE WHEN r.novelty THEN ',novelty' ELSE ',no-novelty' END
               AS condition,
           p.generation AS generation,
           COUNT(*) AS members,
           SUM(i.status = 'nonviable') AS nonviable_members
    FROM run AS r
    JOIN experiment AS e ON e.id = r.experiment_id
    JOIN population AS p ON p.run_id = r.id
    JOIN individual AS i ON i.id = p.individual_id
    WHERE e.name = :experiment AND r.inheritance IN ('darwin', 'lamarck')
    GROUP BY condition, p.generation
)
SELECT born.condition, born.generation, born.born, born.nonviable_born,
       ROUND(1.0 * born.nonviable_born / born.born, 4) AS nonviable_share_born,
       members.members, members.nonviable_members
FROM born
LEFT JOIN members ON members.condition = born.condition AND members.generation = born.generation
ORDER BY born.condition, born.generation
