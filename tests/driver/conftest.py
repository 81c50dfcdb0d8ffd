"""Fixtures for the driver tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from drivertools import MODES, MODES_CONFIG, drive, make_store, snapshot


@pytest.fixture(scope="session")
def reference_store(tmp_path_factory) -> Path:
    """The store of the tiny runs driven once, uninterrupted, inline (read it, never write)."""
    path = tmp_path_factory.mktemp("reference") / "ref.db"
    make_store(path)
    outcomes = drive(path)
    assert [o.status for o in outcomes] == ["done", "done"]
    return path


@pytest.fixture(scope="session")
def reference(reference_store: Path) -> dict:
    """The snapshot of :func:`reference_store`."""
    return snapshot(reference_store)


@pytest.fixture(scope="session")
def modes_store(tmp_path_factory) -> Path:
    """The tiny runs of the distance modes (gated, scaled), driven once inline (read only)."""
    path = tmp_path_factory.mktemp("modes") / "modes.db"
    make_store(path, MODES, MODES_CONFIG)
    outcomes = drive(path)
    assert [o.status for o in outcomes] == ["done", "done"]
    return path


@pytest.fixture(scope="session")
def modes_reference(modes_store: Path) -> dict:
    """The snapshot of :func:`modes_store`."""
    return snapshot(modes_store)
