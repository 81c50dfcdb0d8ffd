"""How fast read commands start: two source trees side by side, alternated, best of N.

    .venv/bin/python scripts/startup.py STORE N BEFORE_TREE [AFTER_TREE]

runs ``lamarckctl --db STORE query 'SELECT 1'`` and ``lamarckctl --db STORE inspect runs`` N
times from each tree (in the tree, its ``lamarckctl`` package first on ``PYTHONPATH``;
AFTER_TREE defaults to this checkout; give STORE as an absolute path), alternating trees so
that a burst of load from other processes hits both, and prints the best wall time and CPU time
(user + system) of each, and their ratios. A tree of an
older commit comes from ``git archive COMMIT | tar -x -C DIR``. ``python -X importtime -m
lamarckctl ...`` shows where a start spends its time.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from pathlib import Path

COMMANDS = (("query", "SELECT 1"), ("inspect", "runs"))


def _once(tree: str, store: str, command: tuple[str, ...]) -> tuple[float, float]:
    env = dict(os.environ, PYTHONPATH=tree)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-m", "lamarckctl", "--db", store, *command],
        env=env, cwd=tree, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        check=False,
    )  # fmt: skip
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        raise SystemExit(f"{tree}: lamarckctl {' '.join(command)} failed: {res.stderr.strip()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    if len(sys.argv) not in (4, 5):
        raise SystemExit(__doc__)
    store, n = sys.argv[1], int(sys.argv[2])
    trees = {"before": sys.argv[3], "after": sys.argv[4] if len(sys.argv) == 5 else "."}
    trees = {k: str(Path(v).resolve()) for k, v in trees.items()}
    best: dict[tuple[str, str], tuple[float, float]] = {}
    for _ in range(n):
        for command in COMMANDS:
            for name, tree in trees.items():
                wall, cpu = _once(tree, store, command)
                w, c = best.get((" ".join(command), name), (float("inf"), float("inf")))
                best[(" ".join(command), name)] = (min(w, wall), min(c, cpu))
    print(f"load average before the last round: {os.getloadavg()[0]:.2f}")
    for command in COMMANDS:
        text = " ".join(command)
        for name in trees:
            w, c = best[(text, name)]
            print(f"lamarckctl {text:<16} {name:<6} best of {n}: {w:.2f} s wall, {c:.2f} s CPU")
        (wb, cb), (wa, ca) = best[(text, "before")], best[(text, "after")]
        print(f"lamarckctl {text:<16} before/after: {wb / wa:.1f}x wall, {cb / ca:.1f}x CPU")


if __name__ == "__main__":
    main()
