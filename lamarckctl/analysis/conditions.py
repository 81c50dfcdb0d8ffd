"""The four conditions of the paper's 2×2 design, re-exported for the analysis.

They live in :mod:`lamarckctl.conditions`, which the run driver imports too; this module keeps the
analysis' own spelling, ``lamarckctl.analysis.conditions``, working.
"""

from __future__ import annotations

from lamarckctl.conditions import CONDITIONS, INHERITANCES, Condition, parse_condition

__all__ = ["Condition", "CONDITIONS", "INHERITANCES", "parse_condition"]
