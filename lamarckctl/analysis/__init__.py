"""Analysis: the paper's statistics, figures and tables, from an experiment's store (SPEC §9).

The layers, from pure to I/O:

- :mod:`lamarckctl.conditions` (re-exported here) — the conditions (inheritance × novelty:
  the paper's four and the modes beyond it) and their CLI spelling, shared with the run driver
  and the store's records.
- :mod:`.stats` — Welch's t-test, Mann–Whitney U, t-based confidence bands, the median split
  and the cap; pure functions on numbers, pinned against SciPy.
- :mod:`.paired`, :mod:`.effects`, :mod:`.power` — the paired t-test and Wilcoxon signed-rank
  test, effect sizes with confidence intervals, and the power of the t-tests; pure too.
- :mod:`.tidy` — :class:`AnalysisData`, the frozen arrays every analysis reads.
- :mod:`.comparisons`, :mod:`.curves`, :mod:`.summary` — the paper's tests (and the paired
  tests over seeds), per-generation curves and the summary table, computed from tidy data.
- :mod:`.plots` — the paper's figures, each drawn on a given matplotlib Axes.
- :mod:`.data` — the only module that reads the store: builds :class:`AnalysisData`.
- :mod:`.report`, :mod:`.export` — the HTML report and the CSV/Parquet tables.

Only the conditions are imported eagerly: SciPy and matplotlib take seconds to import, and the
run driver and CLI need condition names without them. Everything else loads on first use.
"""

from __future__ import annotations

import importlib
from typing import Any

from lamarckctl.conditions import (
    ALL_CONDITIONS,
    CONDITIONS,
    INHERITANCES,
    Condition,
    parse_condition,
    parse_conditions,
)

__all__ = [
    "ALL_CONDITIONS",
    "CONDITIONS",
    "INHERITANCES",
    "Condition",
    "parse_condition",
    "parse_conditions",
    # loaded on first use:
    "AnalysisData",
    "welch",
    "mann_whitney",
    "mean_ci",
    "paired_t",
    "wilcoxon",
    "hedges_g",
    "detectable_effect",
    "runs_needed",
    "summarize",
    "load",
]

_LAZY = {
    "AnalysisData": "lamarckctl.analysis.tidy",
    "welch": "lamarckctl.analysis.stats",
    "mann_whitney": "lamarckctl.analysis.stats",
    "mean_ci": "lamarckctl.analysis.stats",
    "paired_t": "lamarckctl.analysis.paired",
    "wilcoxon": "lamarckctl.analysis.paired",
    "hedges_g": "lamarckctl.analysis.effects",
    "detectable_effect": "lamarckctl.analysis.power",
    "runs_needed": "lamarckctl.analysis.power",
    "summarize": "lamarckctl.analysis.summary",
    "load": "lamarckctl.analysis.data",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'lamarckctl.analysis' has no attribute {name!r}")
