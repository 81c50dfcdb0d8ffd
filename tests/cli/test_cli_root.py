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


def test_a_reader_that_goes_away_ends_the_command_quietly(store_truth):
    """`lamarckctl query … | head -1`: no "internal error", SIGPIPE's status, the store intact."""
    import subprocess
    import sys

    sql = "WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c WHERE x < 200000) "
    cmd = [sys.executable, "-m", "lamarckctl", "--db", str(store_truth.path), "query", "--csv"]
    proc = subprocess.Popen(
        [*cmd, "--", sql + "SELECT x FROM c"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    assert proc.stdout is not None and proc.stderr is not None
    first = proc.stdout.readline()
    proc.stdout.close()  # far less than 200 000 rows were read: the next writes fail
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141
    assert first.strip() == b"x"
    assert err == ""


def test_a_broken_pipe_that_is_not_stdout_is_an_internal_error(store_truth, monkeypatch):
    """A pipe to a worker or a socket breaking is a failure, not a reader that went away."""
    import lamarckctl.cli.console as console

    def broken(*args, **kwargs):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(console, "print_table", broken)
    result = runner.invoke(app, ["--db", str(store_truth.path), "query", "SELECT 1"])
    assert result.exit_code == 1
    assert "internal error (BrokenPipeError" in result.output
