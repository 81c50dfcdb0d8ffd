"""The inheritance study (docs/inheritance.md): what Lamarckian inheritance really transfers.

- ``inheritance.sh``: the study's runs, in the replication's store and experiment, then its
  files (``offspring.sql`` gives one row per offspring).
- :mod:`studies.inheritance.tables`: docs/inheritance.md's tables and figures.
"""
