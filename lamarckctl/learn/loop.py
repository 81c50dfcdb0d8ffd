"""One lifetime of learning: CMA-ES over a fitness function with a fixed budget (SPEC §5).

:func:`learn` knows nothing about bodies or physics: it takes a batch ``evaluate`` callable
(parameter vectors in, fitness out, maximised, NaN = failed) and a starting
:class:`~lamarckctl.learn.state.CmaState`, and returns a frozen :class:`LearningResult`.

Definitions (also in ``docs/learning.md``):

- **initial fitness**: the first candidate evaluated once before learning, outside the budget
  (SPEC §5; the paper's "first fitness evaluation of the offspring"). The first candidate is
  the starting mean unless one is given (``first``: the authors' code evaluates a vector of
  its own, SPEC §12.1). With ``first_in_budget`` it is instead candidate 0 of the first CMA-ES
  generation (the rest of that generation sampled as usual): counted in the budget, told to
  CMA-ES with its generation, and still the initial fitness.
- **generations**: ``ceil(budget / popsize)`` full CMA-ES generations. When the budget is not a
  multiple of the population size the last generation is still complete, so ``n_evals`` can
  exceed the budget by less than one population (CMA-ES cannot update from a partial one).
- **fitness** (locomotion fitness): the best fitness among the initial evaluation and every
  evaluation of the budget; ``best_params`` is the vector that reached it (the first
  candidate if nothing beat the initial fitness). Counting the initial evaluation means an
  individual never scores below the controller it was born with. Ties keep the earliest.
- **curves**: per generation, the best and the mean fitness of that generation's candidates,
  failed (NaN) candidates left out; NaN for a generation in which every candidate failed.

The package is pure: it does not read the clock. Pass ``clock`` (e.g. ``time.perf_counter``)
to get the time spent in CMA-ES (ask + tell) and in ``evaluate``; without it they are None.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lamarckctl.errors import ConfigError
from lamarckctl.learn.engines import make_engine
from lamarckctl.learn.params import MIN_POPSIZE
from lamarckctl.learn.state import CmaState

__all__ = ["LearningResult", "learn", "start_mean", "n_generations", "Evaluate"]

#: The batch fitness function: parameters (k, n) -> fitness (k,), maximised, NaN = failed.
Evaluate = Callable[[np.ndarray], np.ndarray]
#: Progress callback: (generation 1..G, best of the generation, mean of the generation).
OnGeneration = Callable[[int, float, float], None]


@dataclass(frozen=True, eq=False)
class LearningResult:
    """The outcome of one lifetime.

    Attributes:
        initial_fitness: fitness of the first candidate (the start mean unless one was given).
        fitness: the best fitness seen, the initial evaluation included (locomotion fitness).
        best_params: the parameter vector (n,) that reached ``fitness``.
        best_generation: the generation (1..G) of ``best_params``; 0 for the first candidate.
        start_state: the start distribution, with ``rng_state`` set to the generator's state
            when learning began (so the lifetime can be replayed from it alone).
        final_state: the distribution after the last generation, ``rng_state`` set likewise.
        curve_best: best fitness per generation (G,).
        curve_mean: mean fitness per generation (G,), failed candidates left out.
        n_evals: evaluations done within the budget (G * popsize; the initial one excluded
            unless it was part of the first generation).
        n_failed: of those, how many returned NaN.
        engine: the engine name used.
        eig_mode: the eigendecomposition mode used (always ``every`` for ``cmaes``).
        cma_time_s: seconds in ask/tell, or None when no clock was given.
        eval_time_s: seconds in ``evaluate`` (initial evaluation included), or None.
    """

    initial_fitness: float
    fitness: float
    best_params: np.ndarray
    best_generation: int
    start_state: CmaState
    final_state: CmaState
    curve_best: np.ndarray
    curve_mean: np.ndarray
    n_evals: int
    n_failed: int
    engine: str
    eig_mode: str
    cma_time_s: float | None = None
    eval_time_s: float | None = None

    @property
    def generations(self) -> int:
        """CMA-ES generations run."""
        return int(self.curve_best.shape[0])

    @property
    def improved(self) -> bool:
        """Whether learning found something better than the start mean."""
        return self.best_generation > 0


def start_mean(dim: int, rng: np.random.Generator) -> np.ndarray:
    """A random starting mean, uniform in [-1, 1]^dim (SPEC §5's optional random start)."""
    if dim < 1:
        raise ValueError(f"dim must be at least 1, got {dim}")
    return rng.uniform(-1.0, 1.0, size=dim)


def n_generations(budget: int, popsize: int) -> int:
    """CMA-ES generations for a budget: ``ceil(budget / popsize)``."""
    return math.ceil(budget / popsize)


def _evaluate(evaluate: Evaluate, x: np.ndarray) -> np.ndarray:
    f = np.asarray(evaluate(x), dtype=float)
    if f.shape != (x.shape[0],):
        raise ValueError(
            f"evaluate returned fitness of shape {f.shape} for {x.shape[0]} candidates, "
            f"expected ({x.shape[0]},)"
        )
    return f


def _summary(f: np.ndarray) -> tuple[float, float]:
    ok = f[~np.isnan(f)]
    if ok.size == 0:
        return math.nan, math.nan
    return float(np.max(ok)), float(np.mean(ok))


def learn(
    evaluate: Evaluate,
    start: CmaState,
    *,
    rng: np.random.Generator,
    budget: int = 1000,
    popsize: int = 20,
    engine: str = "fast",
    eig_mode: str = "lazy",
    on_generation: OnGeneration | None = None,
    clock: Callable[[], float] | None = None,
    first: np.ndarray | None = None,
    first_in_budget: bool = False,
) -> LearningResult:
    """Learn for one lifetime with CMA-ES (maximising ``evaluate``).

    Args:
        evaluate: batch fitness function, parameters (k, n) -> fitness (k,); called once with
            the start mean (k = 1), then once per generation (k = popsize).
        start: the starting distribution (Darwinian default or inherited).
        rng: the lifetime's generator (``seeding.rng_for(..., Purpose.LEARNING)``); every CMA
            sample is drawn from it, and its state ends up in the result's states.
        budget: evaluations to spend (SPEC: 1000); 0 only evaluates the start mean.
        popsize: CMA-ES population (SPEC: 20).
        engine: ``"fast"`` (default) or ``"cmaes"``.
        eig_mode: ``"lazy"`` (default) or ``"every"`` (fast engine only).
        on_generation: called after each generation with (generation, best, mean).
        clock: a monotonic clock in seconds for the timings; None leaves them out.
        first: the first candidate (n,), evaluated before anything is sampled; None = the
            start mean (SPEC §5). Not the CMA-ES mean: the distribution stays ``start``.
        first_in_budget: evaluate the first candidate as candidate 0 of generation 1 (part of
            the budget, told to CMA-ES) instead of once before learning (SPEC §12.1).

    Returns:
        The :class:`LearningResult`.

    Raises:
        ConfigError: for a negative budget, a popsize below 4 or an unknown engine/mode.
        ValueError: when ``evaluate`` returns the wrong shape, or ``first`` has another
            dimension than ``start``.
    """
    if budget < 0:
        raise ConfigError(f"learning budget must be >= 0 evaluations, got {budget}")
    if popsize < MIN_POPSIZE:
        raise ConfigError(f"CMA-ES popsize must be at least {MIN_POPSIZE}, got {popsize}")
    started = dataclasses.replace(start, rng_state=dict(rng.bit_generator.state))
    opt = make_engine(engine, start, popsize, rng, eig_mode=eig_mode)
    cma_s = 0.0
    eval_s = 0.0

    x0 = np.array(start.mean if first is None else first, dtype=float, copy=True)
    if x0.shape != (start.dim,):
        raise ValueError(f"the first candidate has shape {x0.shape}, expected ({start.dim},)")
    gens = n_generations(budget, popsize)
    inside = first_in_budget and gens > 0
    initial = math.nan
    if not inside:
        t0 = clock() if clock else 0.0
        initial = float(_evaluate(evaluate, x0[None, :])[0])
        if clock:
            eval_s += clock() - t0

    best_f = initial
    best_x = x0
    best_gen = 0
    curve_best = np.full(gens, math.nan)
    curve_mean = np.full(gens, math.nan)
    n_failed = 0

    for g in range(gens):
        t0 = clock() if clock else 0.0
        x = opt.ask()
        if inside and g == 0:
            x[0] = x0  # the first candidate takes the first draw's place in generation 1
        x.setflags(write=False)  # evaluate must not change what tell will be told
        t1 = clock() if clock else 0.0
        f = _evaluate(evaluate, x)
        t2 = clock() if clock else 0.0
        opt.tell(x, f)
        if clock:
            cma_s += (t1 - t0) + (clock() - t2)
            eval_s += t2 - t1

        n_failed += int(np.count_nonzero(np.isnan(f)))
        gen_best, gen_mean = _summary(f)
        curve_best[g], curve_mean[g] = gen_best, gen_mean
        sampled = f
        offset = 0
        if inside and g == 0:
            initial = best_f = float(f[0])
            sampled, offset = f[1:], 1
        best_s, _ = _summary(sampled)
        # NaN never compares greater, so a failed initial evaluation is beaten by any number.
        if not math.isnan(best_s) and (math.isnan(best_f) or best_s > best_f):
            k = offset + int(np.nanargmax(sampled))
            best_f, best_x, best_gen = best_s, x[k].copy(), g + 1
        if on_generation is not None:
            on_generation(g + 1, gen_best, gen_mean)

    return LearningResult(
        initial_fitness=initial,
        fitness=float(best_f),
        best_params=best_x,
        best_generation=best_gen,
        start_state=started,
        final_state=opt.state(),
        curve_best=curve_best,
        curve_mean=curve_mean,
        n_evals=gens * popsize,
        n_failed=n_failed,
        engine=engine,
        eig_mode="every" if engine == "cmaes" else eig_mode,  # what actually ran
        cma_time_s=cma_s if clock else None,
        eval_time_s=eval_s if clock else None,
    )
