"""The default install never imports Dask: only ``--cluster`` (the ``dask`` extra) does."""

from __future__ import annotations

import subprocess
import sys


def test_the_cli_the_driver_and_the_workers_import_without_dask() -> None:
    code = (
        "import sys\n"
        "import lamarckctl.cli.main, lamarckctl.driver, lamarckctl.workers\n"
        "from lamarckctl.workers import make_workers\n"
        "make_workers('inline').close()\n"
        "loaded = sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed'))\n"
        "print(','.join(loaded))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert out.stdout.strip() == ""
