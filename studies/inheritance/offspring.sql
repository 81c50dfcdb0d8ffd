-- One row per offspring of an experiment (docs/inheritance/offspring.csv): its condition, seed,
-- generation and slot, its body (genotype hash), whether it was learned, its distance to its
-- donor (descriptor distance, the paper's similarity; tree edit distance), its initial fitness
-- (its start controller before learning), its learned fitness, and its donor's learned fitness.
-- Offspring of the same seed, generation and slot with the same genotype hash are the same body
-- from the same donor in two conditions (every condition with the same objective shares them in
-- generation 1, where selection has seen only the shared initial population).
SELECT r.inheritance || CASE WHEN r.novelty THEN ',novelty' ELSE ',no-novelty' END AS condition,
       r.seed AS seed,
       i.birth_generation AS generation,
       i.slot AS slot,
       i.origin AS origin,
       i.genotype_hash AS genotype_hash,
       i.n_params AS n_params,
       i.status AS status,
       l.descriptor_distance AS distance,
       l.tree_edit_distance AS tree_edit_distance,
       i.initial_fitness AS initial_fitness,
       i.fitness AS fitness,
       d.status AS donor_status,
       d.fitness AS donor_fitness
FROM run AS r
JOIN experiment AS e ON e.id = r.experiment_id
JOIN individual AS i ON i.run_id = r.id
JOIN parent_link AS l ON l.child_id = i.id AND l.donor
JOIN individual AS d ON d.id = l.parent_id
WHERE e.name = :experiment AND i.birth_generation > 0
ORDER BY r.inheritance, r.novelty, r.seed, i.birth_generation, i.slot
