"""The replication study (docs/replication.md) and its code-regime twin (docs/replication-code.md).

The paper's four conditions at the `replication` preset (the paper text) and at
`replication-code` (the authors' code's rules, SPEC §12.1), seeds 1–5, each seed in a store of
its own:

- ``replicate.sh`` / ``replicate-code.sh``: the campaign, split by seed (each finished seed's
  export committed), then the study's files from every seed folder.
- ``runs.sql``, ``costs.sql``, ``nonviable.sql``: the per-run rows, the cost, the non-viable
  share; ``inherited.py`` (what Lamarckian children started from) and ``novelty_sign.py``
  (what the combined fitness rewards where locomotion fitness is negative).
- :mod:`studies.replication.tables`: docs/replication.md's tables from the committed files.
- :mod:`studies.replication.regimes`: the two regimes side by side (docs/replication-code.md).
- ``pilot.py`` / ``pilot_report.py``: the pilot that chose the scale.
"""
