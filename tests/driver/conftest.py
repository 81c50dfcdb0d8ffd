"""Fixtures for the driver tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from drivertools import drive, make_store, snapshot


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
