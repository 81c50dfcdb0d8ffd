-- What the replication campaign cost (docs/replication/costs.json): runs, individuals,
-- lifetimes learned, their core-seconds, and the campaign's span from its first run's start
-- to its last run's end.
SELECT COUNT(DISTINCT r.id) AS runs,
       COUNT(i.id) AS individuals,
       SUM(i.status = 'ok') AS lifetimes,
       SUM(i.status = 'nonviable') AS nonviable,
       SUM(i.status = 'failed') AS failed,
       ROUND(SUM(i.wall_s), 1) AS core_s,
       ROUND((julianday(MAX(r.finished_at)) - julianday(MIN(r.started_at))) * 86400.0, 1)
           AS span_s
FROM run AS r
JOIN experiment AS e ON e.id = r.experiment_id
LEFT JOIN individual AS i ON i.run_id = r.id
WHERE e.name = :experiment
