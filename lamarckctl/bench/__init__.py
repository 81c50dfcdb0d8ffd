"""Speed benchmarks: what one lifetime of learning and the worker back ends cost, measured.

Below the CLI and above :mod:`lamarckctl.sim`, :mod:`lamarckctl.learn` and
:mod:`lamarckctl.workers`: :mod:`.learn` projects one lifetime against the physics floor and a
naive loop (raw MuJoCo rates from :mod:`lamarckctl.sim.bench`), :mod:`.workers` measures
lifetimes per second on the process pool and on Dask, :mod:`.traffic` the bytes per task and
result and the driver's CPU per result at P = 2172, :mod:`.store` the bytes and seconds of
stored covariances and of giving pruned space back. Numbers are measured, never asserted in
tests; ``lamarckctl bench`` prints them.
"""

from lamarckctl.bench.learn import BodyBench, Plan, bench_body, twelve_hinge_body
from lamarckctl.bench.workers import BenchPlan, WorkersReport, bench_tasks, measure, time_batch

__all__ = [
    "BenchPlan",
    "BodyBench",
    "Plan",
    "WorkersReport",
    "bench_body",
    "bench_tasks",
    "measure",
    "time_batch",
    "twelve_hinge_body",
]
