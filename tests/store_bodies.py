"""Helpers for the store tests that write real bodies and learned states.

Importable from every test directory (pytest puts ``tests/`` on ``sys.path`` for its
``conftest.py``).
"""

from __future__ import annotations

import numpy as np

from lamarckctl.body import Body, descriptors
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.learn.fast import FastEngine
from lamarckctl.learn.state import CmaState


def short_lifetime(start: CmaState, seed: int, popsize: int = 4, generations: int = 2) -> CmaState:
    """What a short lifetime of the fast engine on a smooth objective ends with."""
    engine = FastEngine(start, popsize, np.random.default_rng(seed))
    for _ in range(generations):
        x = engine.ask()
        engine.tell(x, -np.sum((x - 0.3) ** 2, axis=1))
    return engine.state()


def body_fields(body: Body) -> dict:
    """The body's fields of a ``NewIndividual``."""
    return dict(
        genotype=body.to_json(),
        genotype_hash=body.hash,
        n_modules=body.n_modules,
        n_hinges=body.n_hinges,
        n_params=BrainLayout(body.n_hinges).n_params,
        descriptors=descriptors(body),
        viable=body.viable,
    )
