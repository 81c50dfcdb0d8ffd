"""A run on the warp engine: killed and resumed, it equals the uninterrupted run (SPEC §11).

Skipped without the ``gpu`` extra; marked slow: the run's random bodies have many sizes, and Warp
compiles kernels for each new one (227 s on a loaded 2-core machine from a cold cache).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip(
    "mujoco_warp", reason="the gpu extra is not installed (pip install 'lamarckctl[gpu]')"
)

from drivertools import drive, make_store, snapshot  # noqa: E402

from lamarckctl.arithmetic import current  # noqa: E402
from lamarckctl.store.api import Store  # noqa: E402

SCRIPT = Path(__file__).with_name("killrun_script.py")
#: One Lamarckian run with novelty, one generation after the initial population, on warp.
WARP = {
    "evolution": {"mu": 4, "lambda": 4, "n_mutation": 3, "n_crossover": 1, "generations": 1},
    "episode": {"settle_steps": 20, "active_steps": 100, "physics": "warp"},
}
CONDITION = (("lamarck", True, 3),)


def _one_generation(path: Path) -> None:
    make_store(path, CONDITION, WARP)
    with Store.open(path) as st:
        exp = st.list_experiments()[0]
        assert exp.config["episode"]["physics"] == "warp"


@pytest.mark.slow
def test_a_warp_run_killed_and_resumed_equals_the_uninterrupted_run(tmp_path) -> None:
    ref = tmp_path / "ref.db"
    _one_generation(ref)
    assert [o.status for o in drive(ref)] == ["done"]
    with Store.open(ref, readonly=True) as st:
        (run,) = st.list_runs()
        # The run's arithmetic is the warp engine's, not the C engine's.
        assert st.run_arithmetic(run.id).fingerprint == current("warp").key != current().key

    killed = tmp_path / "killed.db"
    _one_generation(killed)
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), str(killed), "individual", "3"],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "PYTHONPATH": str(SCRIPT.parent)},
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr[-2000:]
    with Store.open(killed, readonly=True) as st:
        assert st.count_rows()["individual"] > 0
    assert [o.status for o in drive(killed)] == ["done"]
    assert snapshot(killed) == snapshot(ref)
