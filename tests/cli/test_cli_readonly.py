"""Every read command works on a published store: file and directory read-only, nothing left.

The store is a copy of a finished run's store whose file and directory are made read-only (as
root, also immutable with ``chattr +i``, since root ignores permission bits). Each command must
succeed, and the directory must hold exactly what it held before, byte for byte, with the same
modification times: no ``-wal``, no ``-shm``, no journal.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from lamarckctl.cli.main import app

READ_COMMANDS = [
    ["inspect", "runs"],
    ["inspect", "runs", "--json"],
    ["inspect", "experiments"],
    ["inspect", "run", "1"],
    ["inspect", "individual", "{ind}"],
    ["inspect", "lineage", "{ind}"],
    ["inspect", "best"],
    ["query", "SELECT COUNT(*) AS n FROM individual"],
    ["stats", "welch"],
    ["stats", "mannwhitney"],
    ["stats", "capped"],
    ["stats", "summary"],
    ["plot", "fitness", "-o", "{out}"],
    ["report", "-o", "{out}"],
    ["export", "-o", "{out}"],
    ["db", "check"],
    ["db", "current"],
    ["body", "mjcf", "--individual", "{ind}"],
]


def _state(directory: Path) -> dict[str, tuple[str, int]]:
    return {
        p.name: (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns)
        for p in sorted(directory.iterdir())
    }


@pytest.fixture
def published(finished_store: Path, tmp_path: Path, read_only) -> Path:
    """A read-only copy of the finished store (where this machine can make one read-only)."""
    directory = tmp_path / "published"
    directory.mkdir()
    copy = directory / "store.db"
    shutil.copy2(finished_store, copy)
    read_only(directory)  # where it cannot, nothing written is still caught by the checks
    return copy


def _best_individual(path: Path) -> int:
    with sqlite3.connect(f"file:{path}?mode=ro&immutable=1", uri=True) as con:
        row = con.execute(
            "SELECT individual_id FROM best_params ORDER BY individual_id LIMIT 1"
        ).fetchone()
    return int(row[0])


@pytest.mark.parametrize("command", READ_COMMANDS, ids=" ".join)
def test_a_read_command_works_on_a_read_only_store_and_leaves_nothing(
    runner, published, tmp_path, command
):
    store = published
    before = _state(store.parent)
    ind = _best_individual(store)
    args = [a.format(ind=ind, out=tmp_path / "out") for a in command]
    res = runner.invoke(app, ["--db", str(store), *args])
    assert res.exit_code == 0, res.output
    assert _state(store.parent) == before


def test_render_works_on_a_read_only_store_and_leaves_nothing(published, tmp_path):
    store = published
    before = _state(store.parent)
    ind = _best_individual(store)
    env = {**os.environ, "MUJOCO_GL": "egl"}
    image = tmp_path / "still.png"
    proc = subprocess.run(
        [sys.executable, "-m", "lamarckctl", "--db", str(store), "render", str(ind)]
        + ["-o", str(image), "--width", "64", "--height", "48"],
        env=env,
        capture_output=True,
        text=True,
        timeout=240,
    )
    if proc.returncode != 0 and "EGL" in proc.stderr and "store" not in proc.stderr:
        pytest.skip(f"no EGL context here: {proc.stderr.strip().splitlines()[-1]}")
    assert proc.returncode == 0, proc.stderr
    assert image.stat().st_size > 0
    assert _state(store.parent) == before
