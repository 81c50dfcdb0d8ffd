"""``lamarckctl bench``: the speed benchmarks, measured side by side in one run.

``bench learn`` measures one lifetime of learning against the physics floor and a naive loop
(:mod:`lamarckctl.bench.learn` says what every number means); ``bench workers`` measures
lifetimes per second on the process pool and on Dask (:mod:`lamarckctl.bench.workers`) and
what travels between driver and worker per lifetime at P = 2172 (:mod:`lamarckctl.bench.traffic`);
``bench store`` the bytes and seconds of stored covariances (:mod:`lamarckctl.bench.store`).
This module only chooses the plan and prints.
"""

from __future__ import annotations

import os
from dataclasses import asdict

import typer

from lamarckctl.bounds import MAX_WORKERS
from lamarckctl.cli import checks
from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.options import JSON_RESULTS, PHYSICS

__all__ = ["app"]

app = LamarckTyper(
    help="Speed benchmarks: measured side by side, in one run.",
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"]},
)


@app.command("learn")
def learn_bench(
    json_out: bool = JSON_RESULTS,
    quick: bool = typer.Option(
        False, "--quick", help="Short episodes and slices, projected (about a minute)."
    ),
    threads: int = typer.Option(
        0,
        "--threads",
        help="Threads for the engine; 0 uses every core.",
        callback=checks.bounded(0, MAX_WORKERS, "threads"),
    ),
    physics: str | None = PHYSICS,
) -> None:
    """Measure one lifetime of learning against the physics floor and a naive loop.

    With --physics warp: world-steps/s of the warp engine and the C engine side by side, by
    batch size and by lifetimes in flight, and a paper-scale lifetime projected for each.
    """
    if physics is not None:
        from lamarckctl.sim.physics import require_physics

        require_physics(physics)
        if physics == "warp":
            _physics_bench(json_out, quick, threads)
            return
    from lamarckctl.bench.learn import (
        FULL,
        FULL_ACTIVE,
        FULL_SETTLE,
        QUICK,
        bench_body,
        twelve_hinge_body,
    )
    from lamarckctl.body.examples import example
    from lamarckctl.cli.console import err, print_json

    n_threads = threads or (os.cpu_count() or 1)
    plan = QUICK if quick else FULL
    bodies = [("gecko", example("gecko")), ("spider", example("spider"))]
    bodies.append(("twelve", twelve_hinge_body()))
    results = []
    for name, body in bodies:
        err.print(f"benchmarking {name} ({body.n_hinges} hinges) ...", markup=False)
        results.append(bench_body(name, body, plan, n_threads))
    meta = {
        "quick": quick,
        "threads": n_threads,
        "cpu_count": os.cpu_count(),
        "episode_steps": [plan.settle_steps, plan.active_steps],
        "projected_to": [FULL_SETTLE, FULL_ACTIVE],
    }
    if json_out:
        print_json({"meta": meta, "bodies": {r.body: asdict(r) for r in results}})
        return
    from lamarckctl.cli.console import print_table, table

    cols = [
        ("body", "body", "{}"),
        ("h", "hinges", "{}"),
        ("raw/s 1c", "raw_steps_per_s", "{:,.0f}"),
        ("raw/s 2c", "raw2_steps_per_s", "{:,.0f}"),
        ("engine/s", "engine_steps_per_s", "{:,.0f}"),
        ("vs mj_step", "engine_vs_mj_step", "{:.2f}"),
        ("lifetime s", "lifetime_s", "{:.1f}"),
        ("floor s", "floor_s", "{:.1f}"),
        ("ratio", "ratio_to_floor", "{:.2f}"),
        ("cma share", "cma_share", "{:.3f}"),
        ("naive s", "naive_lifetime_s", "{:.0f}"),
        ("speed-up", "speedup_vs_naive", "{:.1f}"),
    ]
    headers = [title for title, _, _ in cols]
    t = table(
        headers,
        right=headers[1:],
        title=f"bench learn ({'quick' if quick else 'full'}, {n_threads} threads)",
    )
    for r in results:
        row = asdict(r)
        t.add_row(*[fmt.format(row[key]) for _, key, fmt in cols])
    print_table(t)


def _physics_bench(json_out: bool, quick: bool, threads: int) -> None:
    from lamarckctl.bench.physics import FULL_PHYSICS, QUICK_PHYSICS, bench_physics
    from lamarckctl.body.examples import example
    from lamarckctl.cli.console import err, out, print_json, print_table, table

    n_threads = threads or (os.cpu_count() or 1)
    plan = QUICK_PHYSICS if quick else FULL_PHYSICS
    err.print(
        f"benchmarking gecko on both engines: batches {list(plan.batch_sizes)}, lifetimes in "
        f"flight {list(plan.in_flight)} (Warp compiles its kernels for each new size) ...",
        markup=False,
    )
    r = bench_physics("gecko", example("gecko"), plan, n_threads)
    meta = {
        "quick": quick,
        "threads": n_threads,
        "cpu_count": os.cpu_count(),
        "load_average": list(os.getloadavg()),
        "episode_steps": [plan.settle_steps, plan.active_steps],
    }
    if json_out:
        print_json({"meta": meta, **asdict(r)})
        return
    dev = r.device
    headers = (
        "batch", "warp/s", "C/s 1 core", f"C/s {n_threads} threads", "warp / C 1 core", "compile s"
    )  # fmt: skip
    t = table(
        headers,
        right=headers,
        title=f"world-steps/s, one body's batch (warp on {dev['device']}: {dev['name']})",
    )  # fmt: skip
    for row in r.batch:
        t.add_row(
            str(row["batch"]),
            f"{row['warp_steps_per_s']:,.0f}",
            f"{row['c1_steps_per_s']:,.0f}",
            f"{row['c_all_steps_per_s']:,.0f}",
            f"{row['warp_vs_c1']:.3f}",
            f"{row['compile_s']:.1f}",
        )
    print_table(t)
    t = table(
        ("lifetimes in flight", "warp/s", "C/s", "warp / C"),
        right=("lifetimes in flight", "warp/s", "C/s", "warp / C"),
        title="world-steps/s summed over lifetimes in flight (a generation of 20 each)",
    )
    for row in r.in_flight:
        t.add_row(
            str(row["lifetimes"]),
            f"{row['warp_steps_per_s']:,.0f}",
            f"{row['c_steps_per_s']:,.0f}",
            f"{row['warp_vs_c']:.3f}",
        )
    print_table(t)
    life = r.lifetime_s
    out.print(
        f"paper-scale lifetime (1001 x 15000 active steps at batch 20): warp "
        f"{life['warp']:,.0f} s, C one core {life['c_one_core']:,.0f} s, C {n_threads} threads "
        f"{life['c_all_cores']:,.0f} s",
        markup=False,
    )


@app.command("arithmetic")
def arithmetic_bench(
    json_out: bool = JSON_RESULTS,
    scale: list[str] = typer.Option(
        ["replication", "paper"],
        "--scale",
        help="replication (a whole replication-preset lifetime) or paper (a paper-scale "
        "lifetime projected from one generation of episodes and 50 of CMA-ES); repeatable.",
    ),
    repeats: int = typer.Option(
        3,
        "--repeats",
        help="Processes per mode, alternating.",
        callback=checks.bounded(1, 50, "repeats"),
    ),
) -> None:
    """Measure the cost of portable arithmetic: the same lifetimes, portable vs native kernels."""
    from lamarckctl.bench.arithmetic import SCALES, bench_arithmetic
    from lamarckctl.cli.console import err, print_json
    from lamarckctl.errors import ConfigError

    bad = [s for s in scale if s not in SCALES]
    if bad:
        raise ConfigError(f"--scale {bad[0]!r} is unknown; use one of {', '.join(SCALES)}")
    results = []
    for s in scale:
        err.print(f"measuring {s}: {repeats} processes per mode ...", markup=False)
        results.append(bench_arithmetic(s, repeats))
    if json_out:
        print_json({"scales": {r.scale: asdict(r) for r in results}, "cpu_count": os.cpu_count()})
        return
    from lamarckctl.cli.console import print_table, table

    headers = ["scale", "portable s", "native s", "portable / native", "same bits", "keys"]
    t = table(headers, right=headers[1:4], title="bench arithmetic (median of the repeats)")
    for r in results:
        keys = r.fingerprints
        t.add_row(
            r.scale,
            f"{r.portable_s:.2f}",
            f"{r.native_s:.2f}",
            f"{r.ratio:.3f}",
            "yes" if r.fitness_equal else "no",
            "same"
            if keys["portable"] == keys["native"]
            else f"{keys['portable']} / {keys['native']}",
        )
    print_table(t)


@app.command("workers")
def workers_bench(
    json_out: bool = JSON_RESULTS,
    quick: bool = typer.Option(False, "--quick", help="Fewer, shorter lifetimes (about a minute)."),
    traffic_only: bool = typer.Option(
        False,
        "--traffic-only",
        help="Only the bytes per task and result and the driver's CPU per result at P = 2172.",
    ),
) -> None:
    """Lifetimes per second with 1 and 2 workers, and what travels per lifetime at P = 2172."""
    from lamarckctl.bench.traffic import FULL_TRAFFIC, QUICK_TRAFFIC, measure_traffic
    from lamarckctl.bench.workers import FULL, QUICK, measure
    from lamarckctl.cli.console import err, print_json

    def say(line: str) -> None:
        err.print(line, markup=False)

    plan = QUICK if quick else FULL
    report = None if traffic_only else measure(plan, say=say)
    traffic = measure_traffic(QUICK_TRAFFIC if quick else FULL_TRAFFIC, say=say)
    if json_out:
        doc: dict = {"traffic": [asdict(r) for r in traffic]}
        if report is not None:
            doc = {
                "meta": {"quick": quick, **report.meta},
                "backends": {
                    r.backend: {"1": asdict(r.one), "2": asdict(r.two), "efficiency": r.efficiency}
                    for r in report.rows
                },
                "dask": report.dask,
                "identical": report.identical,
                **doc,
            }
        print_json(doc)
        return
    from lamarckctl.cli.console import print_table, table

    if report is not None:
        _print_throughput(report, plan, quick)
    budget = (QUICK_TRAFFIC if quick else FULL_TRAFFIC).budget
    headers = (
        "condition",
        "way",
        "start",
        "final",
        "task MB",
        "result MB",
        "task CPU s",
        "result CPU s",
        "encode s",
    )
    t = table(
        headers,
        right=headers[4:],
        title=f"per lifetime at P = 2172 ({budget} episodes; CPU: the driver's, best of repeats)",
    )
    for r in traffic:
        t.add_row(
            r.condition,
            r.way,
            r.start_codec,
            r.final_codec,
            f"{r.task_bytes / 1e6:.3f}",
            f"{r.result_bytes / 1e6:.3f}",
            f"{r.task_cpu_s:.4f}",
            f"{r.result_cpu_s:.4f}",
            "-" if r.worker_encode_s is None else f"{r.worker_encode_s:.3f}",
        )
    print_table(t)


def _print_throughput(report, plan, quick: bool) -> None:  # type: ignore[no-untyped-def]
    from lamarckctl.cli.console import out, print_table, table

    rows, dask_info, identical = report.rows, report.dask, report.identical
    n_tasks, lifetime = report.n_tasks, report.mean_lifetime_s
    headers = ("back end", "lifetimes/s 1w", "lifetimes/s 2w", "efficiency")
    t = table(
        headers,
        right=headers[1:],
        title=f"bench workers ({'quick' if quick else 'full'}: {n_tasks} lifetimes of "
        f"{lifetime:.2f} s, median of {plan.rounds} rounds)",
    )
    for row in rows:
        t.add_row(
            row.backend,
            f"{row.one.lifetimes_per_s:.3f}",
            f"{row.two.lifetimes_per_s:.3f}",
            f"{row.efficiency:.2f}",
        )
    print_table(t)
    if dask_info is not None:
        out.print(
            f"dask: round trip of a trivial task {dask_info['round_trip_s'] * 1000:.1f} ms "
            f"({dask_info['round_trip_share']:.2%} of a lifetime); measured extra time per "
            f"lifetime vs the process pool {dask_info['extra_s_per_lifetime'] * 1000:+.0f} ms "
            f"({dask_info['extra_share']:+.1%})",
            markup=False,
        )
    out.print(f"identical results on every back end: {'yes' if identical else 'NO'}", markup=False)


@app.command("store")
def store_bench(
    json_out: bool = JSON_RESULTS,
    quick: bool = typer.Option(
        False,
        "--quick",
        help="Only the short budgets (the test preset's and the demo's), no reclaim runs.",
    ),
    chain: int = typer.Option(
        3, "--chain", min=1, help="Lifetimes per lineage (each inherits the previous final)."
    ),
) -> None:
    """Measure bytes, errors and encode/decode seconds of learned covariances, per codec."""
    from threadpoolctl import threadpool_limits

    from lamarckctl.bench.store import CASES, CovBench, bench_lineage, bench_reclaim
    from lamarckctl.cli.console import err, out, print_json

    cases = [c for c in CASES if not quick or c[1] < 400]
    results: list[CovBench] = []
    with threadpool_limits(limits=1):
        for n, budget, popsize in cases:
            err.print(f"learning {chain} Cs at P = {n}, budget {budget}, popsize {popsize} ...")
            results.extend(bench_lineage(n, budget, popsize, chain))
    reclaims = [] if quick else [bench_reclaim(s) for s in ("incremental", "vacuum")]
    if json_out:
        print_json(
            {"cases": [asdict(r) for r in results], "reclaim": [asdict(r) for r in reclaims]}
        )
        return
    from rich.table import Table

    table = Table(title="bench store (1 BLAS thread; seconds are the best of 3)")
    cols = [
        ("P", "n", "{}"),
        ("budget", "budget", "{}"),
        ("pop", "popsize", "{}"),
        ("life", "lifetime", "{}"),
        ("depth", "depth", "{}"),
        ("rows", "rows", "{}"),
        ("max|C-I|", "max_delta", "{:.2e}"),
        ("lowrank MB", "lowrank_bytes", "{:.3f}"),
        ("err", "lowrank_error", "{:.1e}"),
        ("enc+dec s", "lowrank_s", "{:.3f}"),
        ("q10 MB", "q10_bytes", "{:.3f}"),
        ("err", "q10_error", "{:.1e}"),
        ("enc+dec s", "q10_s", "{:.3f}"),
        ("f32-zlib MB", "f32_zlib_bytes", "{:.3f}"),
        ("enc+dec s", "f32_zlib_s", "{:.3f}"),
        ("compact", "compact", "{}"),
    ]
    for title, _, _ in cols:
        table.add_column(title, justify="right")
    for r in results:
        row = asdict(r)
        for key in ("lowrank_bytes", "q10_bytes", "f32_zlib_bytes"):
            row[key] = None if row[key] is None else row[key] / 1e6
        for key in ("lowrank", "q10", "f32_zlib"):
            enc, dec = row[f"{key}_encode_s"], row[f"{key}_decode_s"]
            row[f"{key}_s"] = None if enc is None else enc + dec
        table.add_row(*["-" if row[k] is None else fmt.format(row[k]) for _, k, fmt in cols])
    out.print(table)
    if reclaims:
        rt = Table(title="reclaiming pruned space (6 runs, covariance = none, 12 + 12, 6 gens)")
        for title in (
            "strategy",
            "blob MB",
            "written MB",
            "seconds",
            "peak MB",
            "file MB",
            "live MB",
        ):
            rt.add_column(title, justify="right")
        for rb in reclaims:
            rt.add_row(
                rb.strategy,
                f"{rb.blob_bytes / 1e6:.2f}",
                f"{rb.written_bytes / 1e6:.0f}",
                f"{rb.seconds:.2f}",
                f"{rb.peak_file_bytes / 1e6:.0f}",
                f"{rb.file_bytes / 1e6:.0f}",
                f"{rb.live_bytes / 1e6:.0f}",
            )
        out.print(rt)
