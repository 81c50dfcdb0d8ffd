"""The installed package needs only its declared runtime dependencies.

Typer ships its own copy of click, and click itself is not a dependency of lamarckctl (it may be
present in a development environment through other packages, which would hide the mistake).
"""

import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "lamarckctl"


def test_no_module_imports_click_directly():
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if re.match(r"\s*(import click\b|from click\b)", line):
                offenders.append(f"{path.relative_to(PACKAGE.parent)}:{n}")
    assert offenders == []
