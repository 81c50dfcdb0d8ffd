"""Fixtures shared by every test directory."""

from __future__ import annotations

# isort: off
# First, before anything loads numpy: lamarckctl fixes the floating-point kernels as the process
# starts (lamarckctl.arithmetic), so this process computes as the workers it spawns. Kept above
# the sorted imports (synthetic_store imports numpy).
import lamarckctl  # noqa: F401
# isort: on

import contextlib
import os
import shutil
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from synthetic_store import StoreTruth, build_store

# Warp's compiled kernels (the warp engine's tests, extra ``gpu``) are kept with the interpreter's
# environment, not in the user's home: the first run compiles them (about a minute on the CPU
# device), later runs load them. A cache the caller chose is kept.
os.environ.setdefault("WARP_CACHE_PATH", str(Path(sys.prefix) / "warp-cache"))


def _writable(directory: Path) -> bool:
    probe = directory / ".write-probe"
    try:
        probe.write_bytes(b"")
    except OSError:
        return False
    probe.unlink()
    return True


@pytest.fixture
def read_only() -> Iterator[Callable[[Path], bool]]:
    """Make a directory and its files read-only until the test ends.

    Permission bits do not stop root, so as root the files and the directory are also made
    immutable (``chattr +i``) where the file system allows it. Returns whether writing there
    now really fails; where it does not (root without ``chattr``), a test can still check that
    nothing was written.
    """
    locked: list[Path] = []
    chattr = shutil.which("chattr") if os.geteuid() == 0 else None

    def lock(directory: Path) -> bool:
        paths = [*sorted(directory.iterdir()), directory]
        for p in paths:
            p.chmod(0o555 if p.is_dir() else 0o444)
            locked.append(p)
        if chattr is not None:
            subprocess.run([chattr, "+i", *map(str, paths)], capture_output=True, check=False)
        return not _writable(directory)

    yield lock
    if chattr is not None and locked:
        subprocess.run([chattr, "-i", *map(str, locked)], capture_output=True, check=False)
    for p in reversed(locked):
        with contextlib.suppress(OSError):
            p.chmod(0o755 if p.is_dir() else 0o644)


@pytest.fixture(scope="session")
def store_truth(tmp_path_factory) -> StoreTruth:
    """One synthetic store shared by the tests that only read it."""
    return build_store(tmp_path_factory.mktemp("store") / "synthetic.db")


@pytest.fixture
def make_store(tmp_path):
    """Build a synthetic store with chosen sizes: ``make_store(runs=1)`` -> StoreTruth."""

    def make(**kwargs) -> StoreTruth:
        return build_store(tmp_path / "made.db", **kwargs)

    return make
