-- What the replication campaign cost (docs/replication/costs.json; its runs of the paper's
-- inheritances, darwin and lamarck, so later runs in the same store leave it as it is): runs, individuals,
-- lifetimes learned, their core-seconds, the campaign's span from its first run's start to its
-- last run's end (it includes any time the campaign was stopped), and its active wall time:
-- the time between consecutive individuals written, summed over gaps shorter than 30 minutes,
-- so that the hours the campaign was stopped between sessions are left out (the first
-- lifetime after each restart is left out with them).
WITH written AS (
    SELECT julianday(i.created_at) AS t
    FROM individual AS i
    JOIN run AS r ON r.id = i.run_id
    JOIN experiment AS e ON e.id = r.experiment_id
    WHERE e.name = :experiment AND r.inheritance IN ('darwin', 'lamarck')
),
gaps AS (SELECT (t - LAG(t) OVER (ORDER BY t)) * 86400.0 AS gap FROM written)
SELECT COUNT(DISTINCT r.id) AS runs,
       COUNT(i.id) AS individuals,
       SUM(i.status = 'ok') AS lifetimes,
       SUM(i.status = 'nonviable') AS nonviable,
       SUM(i.status = 'failed') AS failed,
       ROUND(SUM(i.wall_s), 1) AS core_s,
       ROUND((julianday(MAX(r.finished_at)) - julianday(MIN(r.started_at))) * 86400.0, 1)
           AS span_s,
       (SELECT ROUND(SUM(gap), 1) FROM gaps WHERE gap < 1800.0) AS active_s
FROM run AS r
JOIN experiment AS e ON e.id = r.experiment_id
LEFT JOIN individual AS i ON i.run_id = r.id
WHERE e.name = :experiment AND r.inheritance IN ('darwin', 'lamarck')
