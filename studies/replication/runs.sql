-- One row per run of the replication experiment (docs/replication/runs.csv): its condition,
-- seed and status, the mean and max locomotion fitness of its last population, the compute
-- its lifetimes took (core-seconds, the sum of their wall times) and the time between its
-- first start and its end (elapsed_s; it includes any time the campaign was stopped).
-- :paper_only = 1 keeps the paper's two inheritances (darwin, lamarck), 0 every run.
WITH last AS (SELECT run_id, MAX(generation) AS g FROM population GROUP BY run_id)
SELECT r.inheritance || CASE WHEN r.novelty THEN ',novelty' ELSE ',no-novelty' END AS condition,
       r.seed AS seed,
       r.status AS status,
       s.generation AS generation,
       s.mean_fitness AS final_mean_fitness,
       s.max_fitness AS final_max_fitness,
       (SELECT ROUND(SUM(i.wall_s), 1) FROM individual AS i WHERE i.run_id = r.id) AS core_s,
       ROUND((julianday(r.finished_at) - julianday(r.started_at)) * 86400.0, 1) AS elapsed_s
FROM run AS r
JOIN experiment AS e ON e.id = r.experiment_id
JOIN last ON last.run_id = r.id
JOIN generation_stats AS s ON s.run_id = r.id AND s.generation = last.g
WHERE e.name = :experiment
  AND (:paper_only = 0 OR r.inheritance IN ('darwin', 'lamarck'))
ORDER BY r.inheritance, r.novelty, r.seed
