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


HEAVY = ("scipy", "cmaes", "mujoco", "matplotlib", "alembic", "fcl", "dask")


@pytest.mark.parametrize(
    "args", [["query", "SELECT 1"], ["inspect", "runs"], ["inspect", "experiments"], ["--help"]]
)
def test_read_commands_import_nothing_heavy(tmp_path, args):
    # A read command starts fast: what only a run, a figure or an upgrade needs stays unloaded.
    from lamarckctl.store import Store

    path = tmp_path / "s.db"
    with Store.open(path, create=True) as st:
        st.create_experiment("e", {})
    code = (
        "import sys\n"
        "import typer\n"
        "from lamarckctl.cli.main import app\n"
        f"typer.main.get_command(app).main(args={['--db', str(path), *args]!r}, "
        "standalone_mode=False)\n"
        f"heavy = sorted({{m.split('.')[0] for m in sys.modules}} & {set(HEAVY)!r})\n"
        "print('HEAVY', heavy)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "HEAVY []" in res.stdout, res.stdout


@pytest.mark.parametrize(
    "args", [["query", "SELECT 1"], ["inspect", "runs"], ["inspect", "runs", "--all", "--json"]]
)
def test_polling_commands_read_a_store_without_sqlalchemy_or_numpy(store_truth, args):
    # `query` and `inspect runs` are what a researcher polls a running store with: they read it
    # with sqlite3 alone (lamarckctl.store.quick, lamarckctl.store.glance), so that they start
    # without the second that SQLAlchemy and numpy take to import.
    code = (
        "import sys\n"
        "import typer\n"
        "from lamarckctl.cli.main import app\n"
        f"typer.main.get_command(app).main(args={['--db', str(store_truth.path), *args]!r}, "
        "standalone_mode=False)\n"
        "loaded = sorted({m.split('.')[0] for m in sys.modules} & {'sqlalchemy', 'numpy'})\n"
        "print('LOADED', loaded)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "LOADED []" in res.stdout, res.stdout
    if args[0] == "inspect":  # it read the runs, not an error
        assert "lamarck,novelty" in res.stdout, res.stdout
