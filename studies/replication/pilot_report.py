"""Summarise a pilot CSV (studies/replication/pilot.py): a Markdown table and a figure.

    .venv/bin/python studies/replication/pilot_report.py docs/replication/pilot.csv \\
        --figure docs/replication/pilot.png > table.md

Per (active steps, budget): the bodies, the mean initial fitness, best fitness and final-mean
fitness, how many final means score below 0, the median gap best − final mean, and the mean
lifetime wall time.
"""

from __future__ import annotations

import argparse
import csv
import statistics as st
from collections import defaultdict
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", type=Path)
    ap.add_argument("--figure", type=Path)
    args = ap.parse_args()
    rows = list(csv.DictReader(args.csv.open()))
    groups: dict[tuple[int, int], list[dict[str, str]]] = defaultdict(list)
    for r in rows:
        groups[(int(r["active_steps"]), int(r["budget"]))].append(r)
    print(
        "| active steps (s) | budget (CMA gens × pop) | bodies | initial | best | final mean "
        "| final mean < 0 | median best − final mean | wall s |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    points = []
    for (active, budget), g in sorted(groups.items()):
        best = [float(r["best"]) for r in g]
        final = [float(r["final_mean"]) for r in g]
        init = [float(r["initial"]) for r in g]
        wall = [float(r["wall_s"]) for r in g]
        pop = int(g[0]["popsize"])
        gap = st.median(b - f for b, f in zip(best, final, strict=True))
        below = sum(f < 0 for f in final)
        points.append((active, budget, st.mean(best), st.mean(final)))
        print(
            f"| {active} ({active * 0.002:g}) | {budget} ({-(-budget // pop)} × {pop}) | {len(g)} "
            f"| {st.mean(init):.3f} | {st.mean(best):.3f} | {st.mean(final):.3f} "
            f"| {below}/{len(g)} | {gap:.3f} | {st.mean(wall):.1f} |"
        )
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        for active in sorted({p[0] for p in points}):
            pts = [p for p in points if p[0] == active]
            (line,) = ax.plot([p[1] for p in pts], [p[2] for p in pts], "o-",
                              label=f"best, {active * 0.002:g} s")  # fmt: skip
            ax.plot([p[1] for p in pts], [p[3] for p in pts], "s--", color=line.get_color(),
                    label=f"final mean, {active * 0.002:g} s")  # fmt: skip
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("learning budget (episodes)")
        ax.set_ylabel("fitness (mean over bodies)")
        ax.set_title("Pilot: best vs final CMA-ES mean")
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.figure, dpi=120)


if __name__ == "__main__":
    main()
