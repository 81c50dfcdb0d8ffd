-- Did anything evolve? Per condition: the mean and best locomotion fitness of the population
-- at generation 0 and at each run's last generation (averaged over the condition's runs), and
-- the fewest viable members any of its runs has at the end. Non-viable members count as 0, as
-- in the paper's analyses. Used by scripts/demo.sh:
--   lamarckctl --db DB query -- "$(cat scripts/evolution.sql)"
WITH last AS (SELECT run_id, MAX(generation) AS g FROM population GROUP BY run_id),
per AS (
  SELECT r.inheritance || CASE WHEN r.novelty THEN ' + novelty' ELSE '' END AS condition,
         s.run_id AS run_id, s.generation AS generation, s.mean_fitness AS mean_f,
         s.max_fitness AS max_f, s.generation = last.g AS is_last
  FROM generation_stats AS s
  JOIN run AS r ON r.id = s.run_id
  JOIN last ON last.run_id = s.run_id
  WHERE s.generation = 0 OR s.generation = last.g
),
viable AS (
  SELECT p.run_id AS run_id, SUM(i.viable) AS n_viable
  FROM population AS p
  JOIN individual AS i ON i.id = p.individual_id
  JOIN last ON last.run_id = p.run_id AND p.generation = last.g
  GROUP BY p.run_id
)
SELECT per.condition AS condition,
       COUNT(DISTINCT per.run_id) AS runs,
       MAX(per.generation) AS last_gen,
       ROUND(AVG(CASE WHEN per.generation = 0 THEN per.mean_f END), 4) AS gen0_mean,
       ROUND(AVG(CASE WHEN per.generation = 0 THEN per.max_f END), 4) AS gen0_best,
       ROUND(AVG(CASE WHEN per.is_last THEN per.mean_f END), 4) AS last_mean,
       ROUND(AVG(CASE WHEN per.is_last THEN per.max_f END), 4) AS last_best,
       MIN(CASE WHEN per.is_last THEN viable.n_viable END) AS min_viable_last
FROM per JOIN viable ON viable.run_id = per.run_id
GROUP BY per.condition
ORDER BY per.condition
