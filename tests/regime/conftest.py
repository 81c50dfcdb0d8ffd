"""Fixtures of the regime tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from coderuns import make_code_store


@pytest.fixture(scope="session")
def code_store(tmp_path_factory) -> Path:
    """The tiny code-regime runs, driven once (read them, never write)."""
    return make_code_store(tmp_path_factory.mktemp("code") / "code.db")
