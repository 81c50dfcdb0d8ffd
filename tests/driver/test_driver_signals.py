"""Runs under a batch scheduler: SIGTERM stops like Ctrl-C, and no worker outlives its driver.

The driver runs in a child process (``lamarckctl resume --all`` on the tiny runs of
``drivertools``), in a session of its own, so a signal can go to every process of it, as
``scancel`` and a SLURM time limit send it. Processes are found through /proc (Linux only).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from drivertools import alive, descendants, drive, make_store, snapshot

from lamarckctl.store.api import Store

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")

INTERRUPTS = Path(__file__).parents[2] / "lamarckctl" / "driver" / "interrupts.py"
TIMEOUT_S = 120.0


def _start(path: Path, *backend: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "lamarckctl", "--db", str(path), "resume", "--all", *backend],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def _wait_for(what, proc: subprocess.Popen[str], timeout_s: float = TIMEOUT_S):
    """Poll ``what()`` until it is truthy; fails if the driver ends first or time runs out."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = what()
        if value:
            return value
        assert proc.poll() is None, f"the driver ended first: {proc.communicate()[1][-2000:]}"
        time.sleep(0.05)
    raise AssertionError("timed out waiting for the driver")


def _committed(path: Path) -> int:
    with Store.open(path, readonly=True) as st:
        return st.count_rows()["individual"]


def _gone(pids: set[int], timeout_s: float = 30.0) -> set[int]:
    """The processes of ``pids`` still alive once they all ended or ``timeout_s`` passed."""
    deadline = time.monotonic() + timeout_s
    while alive(pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = alive(pids)
    for pid in left:  # never leave them to the next test
        os.kill(pid, signal.SIGKILL)
    return left


def test_sigterm_to_the_job_leaves_runs_interrupted_and_resume_equals_the_uninterrupted_run(
    tmp_path, reference
):
    path = tmp_path / "term.db"
    make_store(path)
    proc = _start(path, "--workers", "2")
    _wait_for(lambda: _committed(path) > 0, proc)
    workers = descendants(proc.pid)
    os.killpg(proc.pid, signal.SIGTERM)  # to the driver and its workers, as scancel does
    _, err = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "interrupted by SIGTERM" in err and "Traceback" not in err
    assert not _gone(workers)
    with Store.open(path, readonly=True) as st:
        runs = st.list_runs()
        assert {r.status.value for r in runs} == {"interrupted"}
        assert {r.message for r in runs} == {"stopped by SIGTERM"}
    assert {o.status for o in drive(path)} == {"done"}  # resume, here in this process
    assert snapshot(path) == reference


@pytest.mark.parametrize(
    "backend",
    [
        ["--workers", "2"],
        # Dask's worker processes watch their parent themselves; slow: a cluster of its own.
        pytest.param(["--cluster", "local:2"], marks=pytest.mark.slow),
    ],
    ids=" ".join,
)
def test_no_worker_outlives_a_killed_driver(tmp_path, backend):
    if "--cluster" in backend:
        pytest.importorskip("distributed")
    path = tmp_path / "kill.db"
    make_store(path)
    proc = _start(path, *backend)
    # The workers and the resource tracker have started, and lifetimes are being committed.
    _wait_for(lambda: _committed(path) > 0, proc)
    below = _wait_for(lambda: (d := descendants(proc.pid)) and len(d) >= 3 and d, proc)
    proc.kill()
    proc.communicate(timeout=TIMEOUT_S)
    assert not _gone(below)


def test_a_second_signal_stops_at_once_even_inside_a_critical_section():
    # Only the standard library: load the module by path, without lamarckctl's imports.
    script = f"""
import importlib.util, os, signal, sys
spec = importlib.util.spec_from_file_location("interrupts", {str(INTERRUPTS)!r})
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
with mod.Interrupts() as intr:
    with intr.critical():
        os.kill(os.getpid(), signal.SIGTERM)
        print("first deferred", flush=True)
        os.kill(os.getpid(), signal.SIGTERM)
        print("still running after the second", flush=True)
"""
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=60
    )
    assert proc.stdout == "first deferred\n"
    assert proc.returncode == -signal.SIGTERM  # ended by the signal itself (a shell sees 143)


def test_a_worker_whose_driver_dies_exits_without_prctl_too(tmp_path):
    # The portable watchdog: a "driver" starts a worker-like child that arms die_with_parent
    # with prctl unavailable, then the driver is killed; the child must end by itself.
    pid_file = tmp_path / "child.pid"
    child = (
        "import sys, time; "
        "from lamarckctl.workers.process import die_with_parent; "
        "die_with_parent(int(sys.argv[1]), use_prctl=False); "
        f"open({str(pid_file)!r}, 'w').write('ok'); "
        "time.sleep(120)"
    )
    driver = (
        "import os, subprocess, sys, time; "
        f"subprocess.Popen([sys.executable, '-c', {child!r}, str(os.getpid())]); time.sleep(120)"
    )
    proc = subprocess.Popen([sys.executable, "-c", driver], start_new_session=True)
    try:
        deadline = time.monotonic() + TIMEOUT_S
        while not pid_file.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert pid_file.exists(), "the child never armed its watchdog"
        below = descendants(proc.pid)
        assert below
    finally:
        proc.kill()
        proc.wait(timeout=30)
    assert not _gone(below)


def test_a_stop_swallowed_by_a_finalizer_is_quiet_and_raised_at_the_next_check():
    # A signal whose handler runs inside a weakref callback (as SQLAlchemy's pool has): Python
    # swallows the exception there. The stop must not be lost nor printed as a traceback.
    script = f"""
import gc, importlib.util, os, signal, sys, weakref
spec = importlib.util.spec_from_file_location("interrupts", {str(INTERRUPTS)!r})
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
class Thing: pass
with mod.Interrupts() as intr:
    thing = Thing()
    ref = weakref.ref(thing, lambda _r: os.kill(os.getpid(), signal.SIGINT))
    del thing
    gc.collect()
    print("after the finalizer", intr.signum, flush=True)
    with intr.critical():
        intr.check()
        print("not inside a critical section", flush=True)
    print("never", flush=True)
"""
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=60
    )
    # check() inside a critical section leaves the stop pending; the section's end raises it.
    assert proc.stdout == (
        f"after the finalizer {int(signal.SIGINT)}\nnot inside a critical section\n"
    )
    assert "Stopped: Ctrl-C" in proc.stderr
    assert "Exception ignored" not in proc.stderr
    assert proc.stderr.count("Traceback") == 1
