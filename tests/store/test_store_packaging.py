"""The migrations ship inside the package, and every package is listed for the wheel."""

from __future__ import annotations

import subprocess
import sys
import tomllib
import zipfile
from importlib import resources
from pathlib import Path

import pytest

from lamarckctl.store.schema import migrations_dir, revisions

ROOT = Path(__file__).resolve().parents[2]


def test_every_package_under_lamarckctl_is_listed_in_pyproject() -> None:
    # pyproject lists packages explicitly (to map lamarckctl.migrations onto migrations/), so a
    # new subpackage must be added there or the wheel silently lacks it.
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for p in (ROOT / "lamarckctl").rglob("__init__.py")
    }
    assert found - listed == set(), "add these to [tool.setuptools] packages in pyproject.toml"
    assert config["package-dir"]["lamarckctl.migrations"] == "migrations"


def test_migrations_are_importable_resources_of_the_installed_package() -> None:
    pkg = resources.files("lamarckctl.migrations")
    assert pkg.joinpath("env.py").is_file() and pkg.joinpath("script.py.mako").is_file()
    assert Path(str(pkg)).resolve() == migrations_dir()
    scripts = sorted(p.name for p in (migrations_dir() / "versions").glob("[0-9]*.py"))
    assert [s[:4] for s in scripts] == revisions()


@pytest.mark.slow
def test_a_built_wheel_contains_the_migrations(tmp_path: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "-w", str(tmp_path), "--no-deps", "-q"],
        check=True,
        capture_output=True,
    )
    (wheel,) = tmp_path.glob("lamarckctl-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"lamarckctl/migrations/env.py", "lamarckctl/migrations/script.py.mako"} <= names
    for rev in revisions():
        assert any(n.startswith(f"lamarckctl/migrations/versions/{rev}_") for n in names), rev
