"""Shared fixtures for store tests: a fake clock and a store over each SQLite back end."""

from __future__ import annotations

import sys
from datetime import UTC, datetime, timedelta
from pathlib import Path

import pytest

from lamarckctl.store import Store

# The family builder is shared with the fixture script and the docs-queries test.
sys.path.insert(0, str(Path(__file__).parent))


class FakeClock:
    """A clock that only moves when told to (no sleeps in tests)."""

    def __init__(self) -> None:
        self.now = datetime(2025, 1, 1, 12, 0, 0, tzinfo=UTC)

    def __call__(self) -> datetime:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += timedelta(seconds=seconds)


@pytest.fixture
def clock() -> FakeClock:
    return FakeClock()


@pytest.fixture(params=["file", "memory"])
def store(request: pytest.FixtureRequest, tmp_path: Path, clock: FakeClock) -> Store:
    """A new store at head, as a SQLite file and in memory (the contract holds for both)."""
    target = ":memory:" if request.param == "memory" else tmp_path / "store.db"
    st = Store.open(target, create=True, clock=clock)
    yield st
    st.close()
