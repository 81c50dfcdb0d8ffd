"""Cross-kernel proof (opt-in: ``make test-machines``): portable arithmetic makes every CPU agree.

Each process here is given the OpenBLAS kernel another CPU would pick (the test hook
``LAMARCKCTL_EMULATE_KERNEL``, see :mod:`lamarckctl.arithmetic.pin`): without portable
arithmetic the kernels give other bits, and the store refuses to mix them; with it, a Lamarckian
run with novelty learned by two workers of different kernels, through the process pool and
through Dask, and a run killed and resumed under another kernel, give the store of an
unhindered run. Skipped where the site has set a kernel (it must be respected, so the
emulation cannot run).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from drivertools import drive, make_store, snapshot

from lamarckctl.arithmetic import current_pin

pytestmark = [
    pytest.mark.machines,
    pytest.mark.skipif(
        current_pin().kernel_source == "site",
        reason="the site set the OpenBLAS kernel: it is respected, so other kernels cannot be "
        "emulated here; run `make test-machines` where the site sets no kernel",
    ),
]

HERE = Path(__file__).parent
KERNELS = ("Sandybridge", "Nehalem", "Prescott")
CONDITIONS = (("lamarck", True, 3),)
LEARN = ["learn", "gecko", "--budget", "60", "--popsize", "12", "--settle-steps", "250",
         "--active-steps", "2500", "--seed", "7", "--json"]  # fmt: skip


def _env(tmp_path: Path, mode: str, kernels: str | None) -> dict[str, str]:
    # This process's pin reaches the children marked as lamarckctl's own (LAMARCKCTL_PINNED),
    # so each child decides afresh for its mode and emulated CPU.
    env = {k: v for k, v in os.environ.items() if "EMULATE" not in k}
    env["LAMARCKCTL_ARITHMETIC"] = mode
    env["PYTHONPATH"] = str(HERE)
    if kernels:
        slots = tmp_path / f"slots-{mode}-{kernels.replace(',', '-')}"
        slots.mkdir(exist_ok=True)
        env["LAMARCKCTL_EMULATE_KERNEL"] = kernels
        env["LAMARCKCTL_EMULATE_KERNEL_DIR"] = str(slots)
    return env


def _learn(tmp_path: Path, mode: str, kernel: str | None) -> dict:
    out = subprocess.run(
        [sys.executable, "-m", "lamarckctl", *LEARN],
        env=_env(tmp_path, mode, kernel), capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    rep = json.loads(out.stdout)
    return {"fitness": rep["fitness"], "curve": rep["curve_mean"], **rep["arithmetic"]}


def test_without_portable_arithmetic_other_kernels_give_other_bits(tmp_path) -> None:
    base = _learn(tmp_path, "native", "Haswell")
    for kernel in KERNELS:
        other = _learn(tmp_path, "native", kernel)
        assert (other["fitness"], other["curve"]) != (base["fitness"], base["curve"]), kernel
        assert other["fingerprint"] != base["fingerprint"] and not other["portable"]


def test_with_portable_arithmetic_every_kernel_gives_the_same_bits(tmp_path) -> None:
    base = _learn(tmp_path, "portable", None)
    assert base["portable"]
    for kernel in KERNELS:
        other = _learn(tmp_path, "portable", kernel)
        assert (other["fitness"], other["curve"], other["fingerprint"]) == (
            base["fitness"],
            base["curve"],
            base["fingerprint"],
        ), kernel


def _pool_run(tmp_path: Path, path: Path, mode: str, backend: str, *extra: str):
    env = _env(tmp_path, mode, "Sandybridge,Nehalem")
    proc = subprocess.run(
        [sys.executable, str(HERE / "poolrun_script.py"), str(path), backend, *extra],
        env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    slots = sorted(Path(env["LAMARCKCTL_EMULATE_KERNEL_DIR"]).iterdir())
    return proc, len(slots)


@pytest.mark.parametrize(("backend", "extra"), [("process", ()), ("dask", ("local:2",))])
def test_two_workers_of_different_kernels_give_the_store_of_an_unhindered_run(
    tmp_path, backend, extra
) -> None:
    clean, mixed = tmp_path / "clean.db", tmp_path / "mixed.db"
    make_store(clean, conditions=CONDITIONS)
    make_store(mixed, conditions=CONDITIONS)
    drive(clean)
    proc, claimed = _pool_run(tmp_path, mixed, "portable", backend, *extra)
    assert proc.returncode == 0, proc.stderr[-2000:]
    # The driver and both workers each took a kernel of the list in turn: the workers differ.
    assert claimed >= 3
    assert snapshot(mixed) == snapshot(clean)


def test_without_it_a_worker_of_another_kernel_is_refused_with_one_line(tmp_path) -> None:
    path = tmp_path / "native.db"
    make_store(path, conditions=CONDITIONS)
    proc, claimed = _pool_run(tmp_path, path, "native", "process")
    assert claimed >= 3 and proc.returncode == 2, proc.stderr[-2000:]
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "computes with arithmetic" in lines[0]


def test_killed_and_resumed_under_another_kernel_equals_the_uninterrupted_run(tmp_path) -> None:
    clean, killed = tmp_path / "clean.db", tmp_path / "killed.db"
    make_store(clean, conditions=CONDITIONS)
    make_store(killed, conditions=CONDITIONS)
    drive(clean)
    first = subprocess.run(
        [sys.executable, str(HERE / "killrun_script.py"), str(killed), "individual", "6"],
        env=_env(tmp_path, "portable", "Sandybridge"), capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert first.returncode == -signal.SIGKILL, first.stderr[-2000:]
    second = subprocess.run(
        [sys.executable, str(HERE / "killrun_script.py"), str(killed), "never", "0"],
        env=_env(tmp_path, "portable", "Nehalem"), capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert second.returncode == 0, second.stderr[-2000:]
    assert snapshot(killed) == snapshot(clean)
