"""Every CLI module imports alone: the shared options and the store path live below the commands."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

CLI = Path(__file__).resolve().parents[2] / "lamarckctl" / "cli"
MODULES = sorted(f"lamarckctl.cli.{p.stem}" for p in CLI.glob("*.py") if p.stem != "__init__")


@pytest.mark.parametrize("module", MODULES)
def test_module_imports_alone(module):
    res = subprocess.run(
        [sys.executable, "-c", f"import {module}"], capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 0, res.stderr


def test_options_import_no_command_module():
    code = (
        "import sys, lamarckctl.cli.options\n"
        "print(sorted(m for m in sys.modules if m.startswith('lamarckctl.cli.')))"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "['lamarckctl.cli.checks', 'lamarckctl.cli.options']"
