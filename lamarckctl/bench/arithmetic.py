"""The cost of portable arithmetic: the same lifetimes under portable and native kernels.

The kernels are fixed when a process loads numpy, so each measurement runs in its own process
(``python -m lamarckctl.bench.arithmetic MODE SCALE``), portable and native alternating, and
the ratios compare measurements taken side by side on one machine:

- ``replication``: a whole lifetime at the replication preset (the gecko, 400 episodes in CMA-ES
  generations of 20, 1000 + 2500 steps), wall time;
- ``paper``: a paper-scale lifetime (1000 episodes of 2500 + 15000 steps) projected from one
  measured CMA-ES generation of episodes and from the CMA-ES arithmetic of all 50 generations
  at the gecko's P, measured whole (its lazy eigendecompositions included).

What the pin changes is the BLAS kernel (CMA-ES sampling, update, eigendecomposition) and
numpy's ufunc dispatch (the controller's tanh); the physics is MuJoCo's either way.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from typing import Any

__all__ = ["SCALES", "ArithmeticBench", "bench_arithmetic", "measure"]

#: What each scale measures (see the module docstring).
SCALES = ("replication", "paper")


@dataclass(frozen=True)
class ArithmeticBench:
    """Seconds per lifetime, measured (``replication``) or projected (``paper``), per mode.

    Attributes:
        scale: ``replication`` or ``paper``.
        portable_s, native_s: the median of the repeats, each mode in its own processes.
        ratio: portable over native (above 1: portable is slower).
        fingerprints: the key each mode computed with (equal when this CPU's own kernels are
            the portable ones).
        fitness_equal: whether the two modes' lifetimes gave the same bits.
        repeats: measurements per mode.
    """

    scale: str
    portable_s: float
    native_s: float
    ratio: float
    fingerprints: dict[str, str]
    fitness_equal: bool
    repeats: int


def measure(scale: str) -> dict[str, Any]:
    """One measurement in this process (its kernels are whatever it loaded with)."""
    import numpy as np

    from lamarckctl.arithmetic import current
    from lamarckctl.body.examples import example
    from lamarckctl.brain.layout import BrainLayout
    from lamarckctl.config import EpisodeSettings, LearningSettings
    from lamarckctl.learn.fast import FastEngine
    from lamarckctl.learn.state import default_state
    from lamarckctl.sim.episode import EpisodeRunner
    from lamarckctl.workers.lifetime import learn_body

    body = example("gecko")
    fp = current().key
    if scale == "replication":
        t0 = time.perf_counter()
        learned = learn_body(
            body,
            LearningSettings(budget=400, popsize=20),
            EpisodeSettings(settle_steps=1000, active_steps=2500),
            root_seed=1,
        )
        return {
            "seconds": time.perf_counter() - t0,
            "fitness": learned.result.fitness.hex(),
            "fingerprint": fp,
        }
    from threadpoolctl import threadpool_limits

    n = BrainLayout(body.n_hinges, False).n_params
    rng = np.random.default_rng(5)
    with threadpool_limits(limits=1):
        runner = EpisodeRunner(body, EpisodeSettings())  # 2500 + 15000 steps
        t0 = time.perf_counter()
        batch = runner.evaluate(rng.normal(scale=0.5, size=(20, n)))
        episodes_s = time.perf_counter() - t0
        engine = FastEngine(default_state(n, 0.5), 20, np.random.default_rng(6))
        t0 = time.perf_counter()
        for _ in range(50):
            xs = engine.ask()
            engine.tell(xs, -np.sum((xs - 0.1) ** 2, axis=1))
        cma_s = time.perf_counter() - t0
    return {
        "seconds": 51 * episodes_s + cma_s,  # the initial evaluation and 50 generations
        "fitness": float(np.sum(batch.fitness)).hex() + float(engine.state().sigma).hex(),
        "fingerprint": fp,
    }


def _child(mode: str, scale: str) -> dict[str, Any]:
    env = {k: v for k, v in os.environ.items() if k != "LAMARCKCTL_ARITHMETIC"}
    env["LAMARCKCTL_ARITHMETIC"] = mode
    out = subprocess.run(
        [sys.executable, "-m", "lamarckctl.bench.arithmetic", scale],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return dict(json.loads(out.stdout))


def bench_arithmetic(scale: str, repeats: int = 3) -> ArithmeticBench:
    """Portable against native at ``scale``, alternating processes, ``repeats`` each."""
    runs: dict[str, list[dict[str, Any]]] = {"portable": [], "native": []}
    for i in range(repeats):
        order = ("portable", "native") if i % 2 == 0 else ("native", "portable")
        for mode in order:
            runs[mode].append(_child(mode, scale))

    def median(mode: str) -> float:
        xs = sorted(r["seconds"] for r in runs[mode])
        return xs[len(xs) // 2]

    p, q = median("portable"), median("native")
    return ArithmeticBench(
        scale=scale,
        portable_s=p,
        native_s=q,
        ratio=p / q,
        fingerprints={m: runs[m][0]["fingerprint"] for m in runs},
        fitness_equal=runs["portable"][0]["fitness"] == runs["native"][0]["fitness"],
        repeats=repeats,
    )


if __name__ == "__main__":
    import lamarckctl  # noqa: F401  (the pin, before numpy loads)

    print(json.dumps(measure(sys.argv[1])))
