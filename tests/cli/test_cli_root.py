"""The root command: --help and --version."""

from typer.testing import CliRunner

from lamarckctl import __version__
from lamarckctl.cli.main import app

runner = CliRunner()


def test_version_prints_the_package_version():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.stdout.strip() == f"lamarckctl {__version__}"


def test_help_lists_the_body_group():
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    assert "body" in result.stdout
