"""The upper bounds of every count and id a user can give, in one place (docs/cli.md lists them).

Far beyond any experiment of the paper's kind, and small enough that a mistyped number is
refused at once instead of running out of memory or time later, or failing to fit the store.
The body's own bounds (parts, hinges, bodies read from JSON) are constants of
:mod:`lamarckctl.body`; the deepest random tree is here, because a config's validation reads it.
"""

from __future__ import annotations

__all__ = [
    "MAX_INTEGER",
    "MAX_POPULATION",
    "MAX_GENERATIONS",
    "MAX_BUDGET",
    "MAX_STEPS",
    "MAX_WORKERS",
    "MAX_SEEDS",
    "MAX_TEXT_CHARS",
    "MAX_RANDOM_DEPTH",
]

#: The largest integer a store column holds (SQLite's signed 64 bits): ids and seeds.
MAX_INTEGER = 2**63 - 1
#: Bodies per population, offspring per generation, initial bodies per depth, CMA-ES candidates
#: per generation, novelty's k.
MAX_POPULATION = 10_000
#: Generations of a run.
MAX_GENERATIONS = 100_000
#: Episodes of one lifetime.
MAX_BUDGET = 10_000_000
#: Physics steps of an episode phase (settle or active): 20 000 simulated seconds.
MAX_STEPS = 10_000_000
#: Worker processes or threads.
MAX_WORKERS = 256
#: Seeds one command names (``--seeds 1-1000``).
MAX_SEEDS = 1_000
#: The longest text file read (a config; body JSON has its own bound), in characters.
MAX_TEXT_CHARS = 1_000_000
#: The deepest random tree drawn (levels, the core is level 1). A tree is drawn in full before
#: the limits prune it to MAX_PARTS, and a draw roughly doubles in size with each level (about
#: 0.3 s at 12 levels, 17 s at 18); past a dozen levels the pruned bodies look alike anyway.
MAX_RANDOM_DEPTH = 12
