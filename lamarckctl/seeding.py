"""Every random stream of a run, derived from its root seed (SPEC §11).

A stream is named by (root seed, generation, individual, purpose): the same name always gives the
same generator, whatever the number of workers or the order of scheduling. Nothing in lamarckctl
draws from global random state.
"""

from __future__ import annotations

import hashlib
from enum import Enum

import numpy as np

__all__ = ["Purpose", "seed_sequence", "rng_for", "seed_int"]


class Purpose(str, Enum):
    """What a random stream is used for; part of the stream's name."""

    INIT_BODY = "init_body"  # a body of the initial population
    SELECTION = "selection"  # the tournaments of one generation
    MUTATION = "mutation"  # the mutation operator of one offspring
    CROSSOVER = "crossover"  # the crossover operator of one offspring
    LEARNING = "learning"  # CMA-ES sampling of one lifetime
    START_MEAN = "start_mean"  # an optional random starting mean
    FIRST_CANDIDATE = "first_candidate"  # the new weights of a lineage's first candidate
    BODY_CLI = "body_cli"  # `lamarckctl body random`


def _purpose_key(purpose: Purpose | str) -> int:
    name = purpose.value if isinstance(purpose, Purpose) else str(purpose)
    # A stable 32-bit key per purpose name (Python's hash() is salted per process).
    return int.from_bytes(hashlib.sha256(name.encode()).digest()[:4], "little")


def seed_sequence(
    root_seed: int, generation: int, individual: int, purpose: Purpose | str
) -> np.random.SeedSequence:
    """The seed sequence of one stream.

    Args:
        root_seed: the run's seed (non-negative).
        generation: the generation the draw belongs to (0 for the initial population).
        individual: the index of the individual within its generation, or 0 when the draw is
            per generation (tournaments).
        purpose: what the stream is for.
    """
    if root_seed < 0 or generation < 0 or individual < 0:
        raise ValueError(
            f"seed parts must be non-negative, got {root_seed=}, {generation=}, {individual=}"
        )
    return np.random.SeedSequence([root_seed, generation, individual, _purpose_key(purpose)])


def rng_for(
    root_seed: int, generation: int, individual: int, purpose: Purpose | str
) -> np.random.Generator:
    """A fresh generator for one named stream (see :func:`seed_sequence`)."""
    return np.random.Generator(
        np.random.PCG64(seed_sequence(root_seed, generation, individual, purpose))
    )


def seed_int(root_seed: int, generation: int, individual: int, purpose: Purpose | str) -> int:
    """A 63-bit integer seed for one named stream, for APIs that take an int (e.g. CMA-ES)."""
    state = seed_sequence(root_seed, generation, individual, purpose).generate_state(2, np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1])) & ((1 << 63) - 1)
