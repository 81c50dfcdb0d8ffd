"""The Dask back end on a 2-process LocalCluster: same results as inline, faults, pinning."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from faults import worker_pids

pytest.importorskip("distributed")

from lamarckctl.body.examples import example  # noqa: E402
from lamarckctl.config import (
    EpisodeSettings,  # noqa: E402
    LearningSettings,  # noqa: E402
)
from lamarckctl.errors import ConfigError, WorkersError  # noqa: E402
from lamarckctl.evolve.selection import Key  # noqa: E402
from lamarckctl.workers import InlineWorkers, LifetimeResult, LifetimeTask  # noqa: E402
from lamarckctl.workers.dask_backend import (  # noqa: E402
    ClusterSpec,
    DaskWorkers,
    PinThreadsPlugin,
    _run_task,
    parse_cluster,
)

EPISODE = EpisodeSettings(settle_steps=50, active_steps=300)


def _task(slot: int, budget: int = 8, body: str = "spider", start=None, run_id=1) -> LifetimeTask:
    return LifetimeTask(
        run_id=run_id,
        key=Key(1, slot),
        body_json=example(body).to_json(),
        start_state=start,
        learning=LearningSettings(budget=budget, popsize=4),
        episode=EPISODE,
        root_seed=11,
    )


def _collect(workers: DaskWorkers, futures: list) -> list[LifetimeResult]:
    pending = set(futures)
    while pending:
        for future in workers.completed(pending, timeout=30):
            pending.discard(future)
    return [f.result() for f in futures]


def _inline(tasks: list[LifetimeTask]) -> list[LifetimeResult]:
    """The reference: the same tasks on the inline back end (BLAS pinned as in a worker)."""
    with InlineWorkers() as inline:
        futures = [inline.submit(t) for t in tasks]
        while not all(f.done() for f in futures):
            inline.completed([f for f in futures if not f.done()])
    return [f.result() for f in futures]


def _pools() -> list[int]:
    """Thread counts of the BLAS/OpenMP pools loaded in this process (runs on a worker)."""
    import numpy  # noqa: F401  (make sure BLAS is loaded)
    from threadpoolctl import threadpool_info

    return [int(p["num_threads"]) for p in threadpool_info()]


def _same(a: LifetimeResult, b: LifetimeResult) -> bool:
    return (
        a.task_id == b.task_id
        and a.status == b.status
        and a.fitness == b.fitness
        and a.initial_fitness == b.initial_fitness
        and np.array_equal(a.best_params, b.best_params)
        and np.array_equal(a.curve_best, b.curve_best)
        and np.array_equal(a.curve_mean, b.curve_mean)
        and a.contacts == b.contacts
        and a.final_state is not None
        and b.final_state is not None
        and a.final_state.equals(b.final_state)
    )


@pytest.fixture(scope="module")
def events() -> list:
    return []


@pytest.fixture(scope="module")
def cluster(events: list):
    workers = DaskWorkers("local:2", on_progress=events.append)
    yield workers
    workers.close(cancel=True)


# -- the --cluster value ---------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "spec"),
    [
        ("local:2", ClusterSpec("local", n_workers=2)),
        (" local:16 ", ClusterSpec("local", n_workers=16)),
        ("slurm:4", ClusterSpec("slurm", n_workers=4)),
        ("local:1x4", ClusterSpec("local", n_workers=1, threads=4)),
        ("tcp://10.0.0.5:8786", ClusterSpec("address", target="tcp://10.0.0.5:8786")),
        ("tls://head:8786", ClusterSpec("address", target="tls://head:8786")),
        ("run/scheduler.json", ClusterSpec("file", target="run/scheduler.json")),
    ],
)
def test_parse_cluster_accepts_the_four_forms(text: str, spec: ClusterSpec) -> None:
    assert parse_cluster(text) == spec


@pytest.mark.parametrize(
    "text",
    [
        "local:0",
        "local:",
        "local:two",
        "slurm:0",
        "slurm:",
        "slurm:x",
        "head:8786",
        "tcp://",
        "",
        "local:2x0",
        "local:2x",
        "local:x2",
        "local:2x3x4",
    ],
)
def test_parse_cluster_rejects_anything_else_naming_the_option(text: str) -> None:
    with pytest.raises(ConfigError, match="--cluster"):
        parse_cluster(text)


def test_a_warp_lifetime_asks_for_a_gpu_slot_only_where_workers_offer_them() -> None:
    from types import SimpleNamespace

    from lamarckctl.config import EpisodeSettings
    from lamarckctl.workers.dask_backend import DaskWorkers

    offered: dict = {"workers": {"a": {"resources": {}}}}
    workers = DaskWorkers.__new__(DaskWorkers)  # no cluster: only the choice is tested
    workers._client = SimpleNamespace(scheduler_info=lambda: offered)
    warp = SimpleNamespace(episode=EpisodeSettings(physics="warp"))
    c = SimpleNamespace(episode=EpisodeSettings())
    workers._gpu = (False, -1e9)
    assert workers._resources(warp) is None  # no GPU workers: run wherever
    offered["workers"]["b"] = {"resources": {"GPU": 8}}
    workers._gpu = (False, -1e9)
    assert workers._resources(warp) == {"GPU": 1}
    assert workers._resources(c) is None  # the C engine's lifetimes run on any worker


def test_slurm_without_sbatch_is_refused_before_anything_starts(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    pytest.importorskip("dask_jobqueue")
    from lamarckctl.workers.factory import check_cluster

    monkeypatch.setenv("PATH", "")
    with pytest.raises(ConfigError, match="no sbatch on PATH"):
        check_cluster("slurm:2")


def test_starting_a_slurm_cluster_keeps_the_drivers_sigint_handler(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    pytest.importorskip("dask_jobqueue")
    import signal
    import sys

    from lamarckctl.workers import slurm

    def handler(*_):
        pass

    previous = signal.signal(signal.SIGINT, handler)
    for name in [m for m in sys.modules if m.split(".")[0] == "dask_jobqueue"]:
        monkeypatch.delitem(sys.modules, name)  # imported afresh: its handler is set again
    monkeypatch.setenv("PATH", "")  # no sbatch: SLURMCluster fails after the import
    try:
        with pytest.raises(Exception):  # noqa: B017 - whatever it fails with, after importing
            slurm.start_slurm_cluster(1)
        assert signal.getsignal(signal.SIGINT) is handler
    finally:
        signal.signal(signal.SIGINT, previous)


def test_the_job_keeper_submits_again_the_jobs_that_ended() -> None:
    from lamarckctl.workers import slurm

    class FakeCluster:  # what JobKeeper reads of a SLURMCluster: its open jobs and scale
        def __init__(self) -> None:
            self.workers = {"0": "job", "1": "job"}
            self.scaled: list[int] = []

        def scale(self, jobs: int) -> None:
            self.scaled.append(jobs)
            self.workers = {str(i): "job" for i in range(jobs)}

    fake = FakeCluster()
    keeper = slurm.JobKeeper(fake, 2)
    keeper._last = -np.inf
    keeper.check()
    assert fake.scaled == [] and keeper.resubmitted == 0  # both jobs open: nothing to do
    del fake.workers["1"]  # dask-jobqueue forgot a job whose workers left
    keeper.check()
    assert fake.scaled == [], "checked again within a few seconds"
    keeper._last = -np.inf
    keeper.check()
    assert fake.scaled == [2] and keeper.resubmitted == 1 and len(fake.workers) == 2


def test_a_worker_with_another_version_refuses_to_set_up_and_to_run() -> None:
    with pytest.raises(RuntimeError, match="same version"):
        PinThreadsPlugin("0.0.0-other").setup(SimpleNamespace(address="tcp://w:1"))
    with pytest.raises(RuntimeError, match="same version"):
        _run_task(_task(0), None, "0.0.0-other")


def test_no_scheduler_at_the_address_is_a_workers_error() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(WorkersError, match=f"no Dask scheduler answered at tcp://127.0.0.1:{port}"):
        DaskWorkers(f"tcp://127.0.0.1:{port}", connect_timeout_s=1.0)


# -- a 2-process LocalCluster ----------------------------------------------------------------
def test_capacity_is_one_lifetime_per_worker_process(cluster: DaskWorkers) -> None:
    assert cluster.capacity == 2
    assert len(set(worker_pids(cluster).values())) == 2


def test_blas_is_pinned_to_one_thread_in_every_worker(cluster: DaskWorkers) -> None:
    per_worker = cluster.client.run(_pools)
    assert len(per_worker) == 2
    assert all(threads and set(threads) == {1} for threads in per_worker.values())
    env = cluster.client.run(lambda: os.environ.get("OPENBLAS_NUM_THREADS"))
    assert set(env.values()) == {"1"}


def test_the_shared_contract_holds_on_a_local_cluster(cluster: DaskWorkers) -> None:
    """tests/workers/test_workers_backends.py's contract, on Dask: results and progress."""
    from test_workers_backends import CFG, EPISODE, _same  # the shared contract's values

    from lamarckctl.evolve import initial_plans

    viable = [p for p in initial_plans(5, (4,), 6) if p.body.viable][:3]
    tasks = [
        LifetimeTask(8, p.key, p.body.to_json(), None, CFG.learning, EPISODE, root_seed=5)
        for p in viable
    ]
    got_events: list = []
    cluster.on_progress, previous = got_events.append, cluster.on_progress
    try:
        results = _collect(cluster, [cluster.submit(t) for t in tasks])
    finally:
        cluster.on_progress = previous
    assert all(_same(a, b) for a, b in zip(results, _inline(tasks), strict=True))
    assert {(e.key, e.generation) for e in got_events} == {
        (t.key, g) for t in tasks for g in (1, 2)
    }


def test_results_equal_those_computed_in_this_process(cluster: DaskWorkers, events: list) -> None:
    (first,) = _inline([_task(0)])
    # An inherited start (a learned distribution), as a Lamarckian offspring gets.
    tasks = [_task(0), _task(1, body="gecko"), _task(2, start=first.final_state)]
    got = _collect(cluster, [cluster.submit(t) for t in tasks])
    want = [first, *_inline(tasks[1:])]
    assert all(r.ok for r in got)
    assert [_same(a, b) for a, b in zip(got, want, strict=True)] == [True, True, True]
    # The inherited start really was used: it differs from a default start.
    assert got[2].fitness != got[0].fitness or not np.array_equal(
        got[2].best_params, got[0].best_params
    )
    seen = {(e.run_id, e.key) for e in events}
    assert {t.task_id for t in tasks} <= seen
    assert {e.total for e in events if e.key == Key(1, 1)} == {2}


@pytest.mark.slow  # tests/driver/test_driver_dask.py kills a worker mid-run by default
def test_a_worker_killed_mid_lifetime_changes_nothing(cluster: DaskWorkers, events: list) -> None:
    events.clear()
    # Ten CMA generations each: long enough to be caught mid-lifetime.
    tasks = [_task(slot, budget=40, body="snake", run_id=2) for slot in range(3)]
    futures = [cluster.submit(t) for t in tasks]
    # A progress event means that lifetime is running now, on some worker.
    deadline = time.monotonic() + 60
    while not events and time.monotonic() < deadline:
        cluster.completed(futures, timeout=0.1)
    assert events, "no lifetime started"
    running = events[0].key
    prefix = f"lifetime-r2-{running}-"
    where = [w for w, keys in cluster.client.processing().items() if any(
        str(k).startswith(prefix) for k in keys)]  # fmt: skip
    assert len(where) == 1
    victim = worker_pids(cluster)[where[0]]
    os.kill(victim, signal.SIGKILL)

    got = _collect(cluster, futures)
    want = _inline(tasks)
    assert [_same(a, b) for a, b in zip(got, want, strict=True)] == [True] * 3
    # The killed lifetime ran again from its start: its first CMA generation was reported twice.
    assert sum(1 for e in events if e.key == running and e.generation == 1) >= 2
    cluster.client.wait_for_workers(2, timeout=60)
    assert victim not in worker_pids(cluster).values()
    # The replacement worker got the pinning plugin too.
    assert all(set(threads) == {1} for threads in cluster.client.run(_pools).values())


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.slow  # tests/driver/test_driver_dask.py loses a scheduler mid-run by default
def test_a_lost_scheduler_stops_with_a_workers_error(tmp_path: Path) -> None:
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bindir = Path(sys.executable).parent
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen(
        [bindir / "dask", "scheduler", "--host", "127.0.0.1", "--port", str(port),
         "--no-dashboard"], **quiet)  # fmt: skip
    worker = subprocess.Popen(
        [bindir / "dask", "worker", address, "--nthreads", "1", "--no-dashboard"], **quiet
    )
    try:
        events: list = []
        workers = DaskWorkers(address, on_progress=events.append, connect_timeout_s=60)
        workers.client.wait_for_workers(1, timeout=60)
        futures = [workers.submit(_task(slot, budget=24, run_id=3)) for slot in range(2)]
        deadline = time.monotonic() + 60
        while not events and time.monotonic() < deadline:
            workers.completed(futures, timeout=0.1)
        assert events, "no lifetime started"
        scheduler.kill()
        scheduler.wait(timeout=30)
        with pytest.raises(WorkersError, match="lost the connection to the Dask scheduler"):
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                workers.completed(futures, timeout=0.5)
        workers.close(cancel=True)
        assert not any(f.done() and not f.cancelled() for f in futures)
    finally:
        for proc in (worker, scheduler):
            proc.kill()
            proc.wait(timeout=30)


@pytest.mark.slow  # a cluster start of its own
def test_capacity_follows_a_cluster_that_grows(monkeypatch: pytest.MonkeyPatch) -> None:
    from lamarckctl.workers import dask_backend

    monkeypatch.setattr(dask_backend, "_THREADS_EVERY_S", 0.0)
    workers = DaskWorkers("local:1")
    try:
        assert workers.capacity == 1
        workers._cluster.scale(2)  # as an adaptive cluster or a queued SLURM job would
        workers.client.wait_for_workers(2, timeout=60)
        assert workers.capacity == 2
        assert set(workers.client.run(_pools).keys()) == set(worker_pids(workers))
        assert all(set(t) == {1} for t in workers.client.run(_pools).values())
    finally:
        workers.close()


@pytest.mark.slow  # a cluster start of its own
def test_a_task_the_scheduler_gives_up_on_is_submitted_again() -> None:
    import dask

    # No reruns by the scheduler: the first worker death is a KilledWorker for the driver.
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        events: list = []
        workers = DaskWorkers("local:2", on_progress=events.append)
    try:
        tasks = [_task(slot, budget=40, body="snake", run_id=4) for slot in range(2)]
        futures = [workers.submit(t) for t in tasks]
        deadline = time.monotonic() + 60
        while not events and time.monotonic() < deadline:
            workers.completed(futures, timeout=0.1)
        assert events, "no lifetime started"
        running = events[0].key
        prefix = f"lifetime-r4-{running}-"
        where = [w for w, keys in workers.client.processing().items() if any(
            str(k).startswith(prefix) for k in keys)]  # fmt: skip
        assert len(where) == 1
        os.kill(worker_pids(workers)[where[0]], signal.SIGKILL)
        got = _collect(workers, futures)
    finally:
        workers.close()
    assert [_same(a, b) for a, b in zip(got, _inline(tasks), strict=True)] == [True, True]
    assert sum(1 for e in events if e.key == running and e.generation == 1) >= 2
