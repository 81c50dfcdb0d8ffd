"""The earlier floating-point fingerprint: one fixed lifetime's result, to the last bit.

Superseded by ``lamarckctl fingerprint`` (docs/reproducing.md), which the campaign scripts now
record; kept because the inheritance study's machine.json has this format, and the slow row
test compares it with this script's output.

A run is a function of its condition, seed and config *and of the machine's floating-point
arithmetic*: the BLAS kernels numpy picks for the CPU (and their SIMD width) round differently,
and a few hundred CMA-ES episodes amplify a difference in the 17th digit into a different
lifetime (docs/reproducing.md). A committed row reproduces bit for bit only on a machine whose
arithmetic matches the one that made it. The fingerprint is cheap to compare: the pilot's
gecko lifetime at 60 episodes of 250 + 2500 steps (studies/replication/pilot.py, its first row; about 5 s),
whose best and final-mean fitness differ in their last digits between such machines.

    .venv/bin/python scripts/fingerprint.py [-o machine.json]

prints (or writes) JSON: the CPU, numpy's BLAS as it runs (library, version, the kernels chosen
for the CPU, OPENBLAS_CORETYPE if set), the MuJoCo version, and the lifetime's best and
final-mean fitness as exact decimal strings. Two machines match when the two fitnesses do; that
is necessary for two runs to agree bit for bit, not sufficient (the lifetime is one small body).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import lamarckctl  # noqa: E402, F401  (first: the arithmetic is fixed before numpy loads)

#: The fields that decide whether two machines' arithmetic matches.
KEYS = ("best", "final_mean")


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _blas() -> str:
    """numpy's BLAS as it runs here: library, version and the kernel chosen for this CPU."""
    import numpy  # noqa: F401  (loads the BLAS that threadpoolctl reports)
    from threadpoolctl import threadpool_info

    libs = [
        f"{i.get('internal_api')} {i.get('version')} ({i.get('architecture', 'unknown')} kernels)"
        for i in threadpool_info()
        if i.get("user_api") == "blas"
    ]
    coretype = os.environ.get("OPENBLAS_CORETYPE")
    if coretype:
        libs.append(f"OPENBLAS_CORETYPE={coretype}")
    return "; ".join(libs) or "unknown"


def fingerprint() -> dict[str, Any]:
    """The fixed lifetime's result on this machine, with what describes the machine."""
    import mujoco
    import pilot

    body = dict(pilot.bodies(0))["gecko"]
    row = pilot.one(("gecko", body, 2500, 60, 250))
    return {
        "cpu": _cpu(),
        "blas": _blas(),
        "mujoco": mujoco.__version__,
        "lifetime": "gecko, 60 episodes of 250 + 2500 steps, root seed 7 (studies/replication/pilot.py)",
        "best": repr(float(row["best"])),
        "final_mean": repr(float(row["final_mean"])),
    }


def matches(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two fingerprints have the same arithmetic: both fitnesses present, finite and
    equal to the bit. A match is necessary, not sufficient: the lifetime is a small body."""

    def ok(x: Any) -> bool:
        try:
            return math.isfinite(float(x))
        except (TypeError, ValueError):
            return False

    return all(ok(a.get(k)) and ok(b.get(k)) and a[k] == b[k] for k in KEYS)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", type=Path, help="write the JSON here instead of stdout")
    args = ap.parse_args(argv)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # one BLAS thread, as in a worker; before numpy loads
    text = json.dumps(fingerprint(), indent=2) + "\n"
    if args.out is None:
        sys.stdout.write(text)
    else:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
