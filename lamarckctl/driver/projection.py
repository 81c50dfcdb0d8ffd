"""What an experiment will cost before it starts: lifetimes, physics steps, store size.

``lamarckctl init`` and ``lamarckctl run --dry-run`` print this for the config (SPEC §10 gives the
paper's scale: 1530 lifetimes and about 2.7e10 physics steps per run). Every number is an upper
bound for what the config can produce: every body viable (a non-viable body is neither simulated
nor given a CMA state) and every controller as large as the hinge limit allows.

Store size per run, from :mod:`lamarckctl.store.size`: every individual's vectors (start and
final mean and paths, best parameters), rows and learning curve, plus the final covariances the
retention setting keeps. With the ``compact`` codec a final covariance is the lifetime's
factored change when the ``fast`` engine can hand it over ((popsize + 1) x CMA generations
vectors, at most n / 5) and that is smaller than the 10-bit dense encoding; in a Lamarckian
run, an individual born at generation g is rebuilt through at most g + 1 factored finals, so
from generation :data:`~lamarckctl.store.covariance.MAX_CHAIN_DEPTH` on (or once the chain's
vectors would pass n / 2) it is counted as dense. Start covariances are never stored.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lamarckctl.body.modules import MAX_HINGES
from lamarckctl.brain.layout import n_params
from lamarckctl.config import ExperimentConfig
from lamarckctl.store.codecs import COMPACT
from lamarckctl.store.covariance import MAX_CHAIN_DEPTH, MAX_CHAIN_ROWS_PER_DIM
from lamarckctl.store.size import dense_bytes, individual_bytes, lowrank_bytes

__all__ = ["Projection", "project"]

# The fast engine's own limit on the vectors it tracks (lamarckctl.learn.fast).
_ENGINE_ROWS_PER_DIM = 0.2


@dataclass(frozen=True)
class Projection:
    """The cost of one run of a config (upper bounds).

    Attributes:
        individuals: individuals per run (the initial population and every offspring).
        steps_per_lifetime: physics steps of one lifetime: the settle phase once, and the
            active phase of the initial evaluation and of every CMA-ES candidate.
        n_params: the controller size counted (the hinge limit's).
        darwin_bytes, lamarck_bytes: the store size of one run of each paper inheritance
            (:meth:`run_bytes` for any inheritance).
        final_codec: how a final covariance is counted (``lowrank-f32`` or a dense codec).
    """

    individuals: int
    steps_per_lifetime: int
    n_params: int
    darwin_bytes: float
    lamarck_bytes: float
    final_codec: str

    @property
    def physics_steps(self) -> int:
        """Physics steps per run."""
        return self.individuals * self.steps_per_lifetime

    def run_bytes(self, inheritance: str) -> float:
        """The store size of one run of ``inheritance``.

        A run whose children start from the identity (``darwin``, ``lamarck-mean``) stores every
        final C relative to I; one that hands over the donor's C (``lamarck`` and the other
        modes) stores chains of them, counted as ``lamarck``'s (an upper bound for the modes
        that hand it over to only some children).
        """
        if inheritance in ("darwin", "lamarck-mean"):
            return self.darwin_bytes
        return self.lamarck_bytes


def project(cfg: ExperimentConfig) -> Projection:
    """The :class:`Projection` of one run of ``cfg``."""
    ev, lr = cfg.evolution, cfg.learning
    n_init = len(cfg.body.init_depths) * cfg.body.init_per_depth
    individuals = n_init + ev.generations * ev.lambda_
    n = n_params(MAX_HINGES, cfg.episode.joint_velocity_inputs)
    popsize = lr.popsize_for(n)  # the largest body's (the log rule grows with P)
    cma_generations = math.ceil(lr.budget / popsize)
    steps = cfg.episode.settle_steps + (1 + cma_generations * popsize) * cfg.episode.active_steps
    codec = cfg.store.codec
    dense = dense_bytes(n, codec)
    rows = (popsize + 1) * cma_generations
    factored = lowrank_bytes(n, rows)
    usable = (
        codec == COMPACT
        and lr.engine == "fast"
        and rows <= _ENGINE_ROWS_PER_DIM * n
        and factored < dense
    )
    own = factored if usable else dense

    def ind(final: float) -> float:
        return individual_bytes(n, final, cma_generations)

    # Lamarckian: chains of factored finals are cut (stored dense) past a depth.
    depth = min(MAX_CHAIN_DEPTH, math.floor(MAX_CHAIN_ROWS_PER_DIM * n / rows)) if usable else 0
    born_by_generation = [n_init] + [ev.lambda_] * ev.generations
    lamarck_finals = [own if g < depth else max(own, dense) for g in range(ev.generations + 1)]
    policy = cfg.store.covariance
    if policy == "none":
        # Only the last population's finals stay, and the donors a factored one needs.
        keep_d = ev.mu
        keep_l = ev.mu * max(1, min(depth, ev.generations + 1))
        darwin = individuals * ind(0.0) + keep_d * own * 1.02
        lamarck = individuals * ind(0.0) + keep_l * max(lamarck_finals) * 1.02
    else:  # all, and parents (any individual may turn out to be a donor)
        darwin = individuals * ind(own)
        lamarck = sum(k * ind(f) for k, f in zip(born_by_generation, lamarck_finals, strict=True))
    return Projection(
        individuals=individuals,
        steps_per_lifetime=steps,
        n_params=n,
        darwin_bytes=darwin,
        lamarck_bytes=lamarck,
        final_codec="lowrank-f32" if usable else ("triu-q10-zlib" if codec == COMPACT else codec),
    )
