"""SLURM for real, on this machine: ``--cluster slurm:N``, a cancelled worker job, a driver job
that runs out of time. Opt-in: ``make test-slurm`` (marker ``slurm``; not part of ``make test``).

The module brings a one-node SLURM up with ``scripts/slurm-local.sh up`` (root installs the
packages if missing) and down again at the end; one that is already up is used and left up.
Every run is a test-preset run, compared with the same run on the process pool. The driver job
that runs out of time does so on any machine: its worker job is suspended after the first
lifetime is committed (work sized to outlast the limit would not be, on a faster machine).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "driver"))
from drivertools import snapshot  # noqa: E402

from lamarckctl.store.api import Store  # noqa: E402

pytest.importorskip("dask_jobqueue")
pytestmark = pytest.mark.slurm

ROOT = Path(__file__).parents[2]
SCRIPT = ROOT / "scripts" / "slurm-local.sh"
SBATCH = ROOT / "scripts" / "slurm-driver.sbatch"
CONDITION = "lamarck,novelty"
SEEDS = "1-3"
TIMEOUT_S = 600


@pytest.fixture(scope="module")
def slurm() -> Iterator[dict[str, str]]:
    """The environment of SLURM's commands and of lamarckctl, SLURM up on this machine."""
    if sys.platform != "linux":
        pytest.skip("scripts/slurm-local.sh is for Linux")
    up = subprocess.run(["bash", str(SCRIPT), "up"], capture_output=True, text=True)
    ours = up.returncode == 0
    if not ours and "already up" not in up.stderr:
        pytest.fail(f"slurm-local.sh up failed:\n{up.stderr}")
    exports = subprocess.run(["bash", str(SCRIPT), "env"], capture_output=True, text=True)
    env = dict(os.environ)
    # "export SLURM_CONF=... DASK_JOBQUEUE__SLURM__INTERFACE=lo": everything on 127.0.0.1.
    env.update(kv.split("=", 1) for kv in exports.stdout.split()[1:])
    assert env["SLURM_CONF"] and env["DASK_JOBQUEUE__SLURM__INTERFACE"] == "lo"
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env['PATH']}"
    try:
        yield env
    finally:
        if ours:
            down = subprocess.run(["bash", str(SCRIPT), "down"], capture_output=True, text=True)
            assert down.returncode == 0, down.stderr


def _lamarckctl(env, cwd: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        [sys.executable, "-m", "lamarckctl", *args],
        env=env,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    if check:
        assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def _new_store(env, cwd: Path, name: str) -> Path:
    path = cwd / name
    _lamarckctl(env, cwd, "--db", str(path), "init", "--preset", "test")
    return path


def _run_args(path: Path, seeds: str) -> list[str]:
    return ["--db", str(path), "run", "--conditions", CONDITION, "--seeds", seeds]


def _jobs(env, name: str, states: str | None = None) -> list[str]:
    """Ids of the queued or running jobs called ``name`` (only those in ``states``, e.g. ``R``,
    when given)."""
    where = ["-t", states] if states else []
    out = subprocess.run(
        ["squeue", "-h", "-n", name, "-o", "%i", *where], env=env, capture_output=True, text=True
    )
    return out.stdout.split()


def _registered(cwd: Path, job: str) -> bool:
    """Whether the worker of ``job`` has joined its scheduler (from sbatch's slurm-JOB.out)."""
    log = cwd / f"slurm-{job}.out"
    return log.exists() and "Registered to:" in log.read_text()


def _committed(path: Path) -> int:
    if not path.exists():
        return 0
    try:
        with Store.open(path, readonly=True) as st:
            return st.count_rows()["individual"]
    except Exception:  # the driver is still creating it
        return 0


def _learned(path: Path) -> int:
    """Individuals whose lifetime a worker learned (a non-viable body is committed without)."""
    if not path.exists():
        return 0
    try:
        with Store.open(path, readonly=True) as st:
            rows = st.query("SELECT count(*) AS n FROM individual WHERE wall_s IS NOT NULL").rows
            return int(rows[0][0])
    except Exception:  # the driver is still creating it
        return 0


def _wait_for(what, timeout_s: float = TIMEOUT_S, poll_s: float = 0.2):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = what()
        if value:
            return value
        time.sleep(poll_s)
    raise AssertionError("timed out")


@pytest.fixture(scope="module")
def reference(tmp_path_factory, slurm) -> dict:
    """The snapshot of the same runs on the process pool (2 workers), keyed by run."""
    cwd = tmp_path_factory.mktemp("pool")
    path = _new_store(slurm, cwd, "pool.db")
    _lamarckctl(slurm, cwd, *_run_args(path, SEEDS), "--workers", "2")
    return snapshot(path)


def _equal_to_reference(path: Path, reference: dict) -> None:
    got = snapshot(path)
    assert got, "no runs"
    for key, data in got.items():
        assert data["status"] == "done"
        assert data == reference[key], f"run {key} differs from the process pool's"


def test_a_run_on_slurm_worker_jobs_equals_the_process_pool(tmp_path, slurm, reference):
    path = _new_store(slurm, tmp_path, "slurm.db")
    proc = _lamarckctl(slurm, tmp_path, *_run_args(path, "1"), "--cluster", "slurm:2")
    assert "Traceback" not in proc.stderr
    _equal_to_reference(path, reference)
    # The driver cancelled its worker jobs when it finished.
    _wait_for(lambda: not _jobs(slurm, "lamarck-worker"), timeout_s=30)
    # Both jobs' workers ran here, on the loopback interface (sbatch's slurm-JOB.out files).
    logs = [p.read_text() for p in tmp_path.glob("slurm-*.out")]
    assert len(logs) == 2, logs
    assert all("Registered to:" in log and "tcp://127.0.0.1:" in log for log in logs), logs


def test_a_cancelled_worker_job_leaves_the_run_equal(tmp_path, slurm, reference):
    path = _new_store(slurm, tmp_path, "scancel.db")
    driver = subprocess.Popen(
        [sys.executable, "-m", "lamarckctl", *_run_args(path, SEEDS), "--cluster", "slurm:2"],
        env=slurm,
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        jobs = _wait_for(lambda: len(j := _jobs(slurm, "lamarck-worker")) == 2 and j)
        # Both workers have joined the scheduler (a job cancelled before its worker joined is
        # never noticed, so never replaced), and lifetimes are under way on them.
        _wait_for(lambda: all(_registered(tmp_path, job) for job in jobs), poll_s=0.5)
        time.sleep(5.0)
        assert driver.poll() is None, "the run ended before a job could be cancelled"
        subprocess.run(["scancel", jobs[0]], env=slurm, check=True)
        # The driver submits a job in its place once the cancelled job's worker has left.
        seen: set[str] = set()
        while driver.poll() is None:
            seen.update(_jobs(slurm, "lamarck-worker"))
            time.sleep(0.5)
        _, err = driver.communicate(timeout=TIMEOUT_S)
    finally:
        if driver.poll() is None:
            driver.kill()
    assert driver.returncode == 0, err[-3000:]
    assert seen - set(jobs), "no job was submitted in place of the cancelled one"
    _equal_to_reference(path, reference)
    _wait_for(lambda: not _jobs(slurm, "lamarck-worker"), timeout_s=30)


def test_a_driver_job_out_of_time_leaves_runs_interrupted_and_resume_finishes_equal(
    tmp_path, slurm, reference
):
    path = tmp_path / "batch.db"
    _lamarckctl(slurm, tmp_path, "--db", str(path), "init", "--preset", "test")
    env = {**slurm, "LAMARCK_WORKER_JOBS": "1"}
    submit = subprocess.run(
        ["sbatch", "--parsable", "--time=1", "--output=driver-%j.out", str(SBATCH), str(path),
         "--conditions", CONDITION, "--seeds", SEEDS],
        env=env, cwd=tmp_path, capture_output=True, text=True, check=True,
    )  # fmt: skip
    job = submit.stdout.strip().split(";")[0]

    def state() -> str | None:
        out = subprocess.run(
            ["scontrol", "-o", "show", "job", job], env=slurm, capture_output=True, text=True
        ).stdout
        fields = dict(f.split("=", 1) for f in out.split() if "=" in f)
        st = fields.get("JobState")
        return st if st not in (None, "PENDING", "RUNNING", "COMPLETING") else None

    # The driver must run out of time whatever the machine's speed: once a worker has learned
    # its first lifetime (non-viable bodies are committed without one, while the worker job may
    # still be pending), the running worker job is suspended (SIGSTOP to its processes), so no
    # lifetime finishes after that and the driver waits on them until its 1-minute limit.
    _wait_for(lambda: _learned(path) > 0 or state() is not None, timeout_s=120, poll_s=0.1)
    assert state() is None, "the driver job ended before its first lifetime was learned"
    workers = _wait_for(lambda: _jobs(slurm, "lamarck-worker", "R"), timeout_s=30)
    try:
        subprocess.run(["scontrol", "suspend", workers[0]], env=slurm, check=True)
        # The limit is 1 minute; slurmctld checks it about every 30 s, then KillWait (30 s).
        final = _wait_for(state, timeout_s=240, poll_s=1.0)
        log = (tmp_path / f"driver-{job}.out").read_text()
        assert final == "TIMEOUT", log[-3000:]
        assert "interrupted by SIGTERM" in log and "Traceback" not in log, log[-3000:]
        with Store.open(path, readonly=True) as st:
            runs = st.list_runs()
        assert runs and {r.status.value for r in runs} <= {"interrupted", "done"}
        assert "interrupted" in {r.status.value for r in runs}
        assert _committed(path) > 0
        # The driver cancelled its (suspended) worker job on its way out.
        _wait_for(lambda: not _jobs(slurm, "lamarck-worker"), timeout_s=30)
    finally:
        for left in _jobs(slurm, "lamarck-worker"):  # never leave a stopped job behind
            subprocess.run(["scancel", left], env=slurm, check=False)
    _lamarckctl(slurm, tmp_path, "--db", str(path), "resume", "--all", "--cluster", "slurm:2")
    _equal_to_reference(path, reference)
    _wait_for(lambda: not _jobs(slurm, "lamarck-worker"), timeout_s=30)
