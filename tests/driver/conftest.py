"""Fixtures for the driver tests."""

from __future__ import annotations

import pytest
from drivertools import drive, make_store, snapshot


@pytest.fixture(scope="session")
def reference(tmp_path_factory) -> dict:
    """The snapshot of the tiny runs driven once, uninterrupted, inline."""
    path = tmp_path_factory.mktemp("reference") / "ref.db"
    make_store(path)
    outcomes = drive(path)
    assert [o.status for o in outcomes] == ["done", "done"]
    return snapshot(path)
