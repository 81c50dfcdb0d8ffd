"""This machine's floating-point fingerprint: one fixed lifetime's result, to the last bit.

A run is a function of its condition, seed and config *and of the machine's floating-point
arithmetic*: the BLAS kernels numpy picks for the CPU (and their SIMD width) round differently,
and a few hundred CMA-ES episodes amplify a difference in the 17th digit into a different
lifetime (docs/reproducing.md). A committed row reproduces bit for bit only on a machine whose
arithmetic matches the one that made it. The fingerprint is cheap to compare: the pilot's
gecko lifetime at 60 episodes of 250 + 2500 steps (scripts/pilot.py, its first row; about 5 s),
whose best and final-mean fitness differ in their last digits between such machines.

    .venv/bin/python scripts/fingerprint.py [-o machine.json]

prints (or writes) JSON: the CPU, numpy's BLAS, the MuJoCo version, and the lifetime's best and
final-mean fitness as exact decimal strings. Two machines match when the two fitnesses do.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path
from typing import Any

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

sys.path.insert(0, str(Path(__file__).resolve().parent))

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
    import numpy as np

    try:
        config = np.show_config(mode="dicts")
        blas = config["Build Dependencies"]["blas"]
        return f"{blas.get('name')} {blas.get('version')}"
    except Exception:  # numpy's config layout is not an API
        return "unknown"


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
        "lifetime": "gecko, 60 episodes of 250 + 2500 steps, root seed 7 (scripts/pilot.py)",
        "best": repr(float(row["best"])),
        "final_mean": repr(float(row["final_mean"])),
    }


def matches(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two fingerprints have the same arithmetic (their fitnesses agree to the bit)."""
    return all(a.get(k) == b.get(k) for k in KEYS)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", type=Path, help="write the JSON here instead of stdout")
    args = ap.parse_args(argv)
    text = json.dumps(fingerprint(), indent=2) + "\n"
    if args.out is None:
        sys.stdout.write(text)
    else:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
