"""Novelty's sign: what locomotion × novelty rewards when locomotion fitness is negative.

The combined fitness of the paper is f_loc × novelty (SPEC §7.1). For a body with f_loc < 0
more novelty makes it *worse*, so where most offspring score below zero the novelty conditions
select for less novelty, not more. For every run of an experiment and every generation g this
script reads the individuals born at g (generation 0: the initial population) and writes one
row per condition and generation, the runs of its seeds pooled:

- ``learned``: born individuals that learned (status ok);
- ``negative`` / ``negative_share``: of those, how many have f_loc < 0;
- ``rho_novelty_combined``: Spearman's ρ between novelty and combined fitness among the
  negative ones (−1: the more novel, the lower the combined fitness);
- ``rho_novelty_survived``: Spearman's ρ between novelty and surviving into P_g (1 or 0) among
  the negative ones, in the novelty conditions (what selection then did; empty without
  novelty or without both outcomes).

Novelty is each individual's at birth, recomputed from the run's archive as the run's config
scores it (``novelty.k``, ``novelty.archive``): against every entry of generations ≤ g.

    .venv/bin/python studies/replication/novelty_sign.py STORE --experiment NAME --csv OUT.csv
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path
from typing import Any

FIELDS = [
    "condition",
    "generation",
    "learned",
    "negative",
    "negative_share",
    "rho_novelty_combined",
    "rho_novelty_survived",
]


def _rho(x: list[float], y: list[float]) -> float | None:
    from scipy.stats import spearmanr

    if len(x) < 3 or len(set(x)) < 2 or len(set(y)) < 2:
        return None
    value = float(spearmanr(x, y).statistic)
    return None if math.isnan(value) else value


def _r(x: float | None) -> float | None:
    return None if x is None else round(x, 3)


def birth_novelty(store: Any, run: Any, cfg: Any) -> dict[int, float]:
    """Each learned individual's novelty at its birth generation, by individual id."""
    import numpy as np

    from lamarckctl.evolve.novelty import novelty_scores

    archive = store.archive(run.id)
    row_of = {e.individual_id: i for i, e in enumerate(archive)}
    desc = np.array([e.descriptors for e in archive], dtype=float)
    gens = np.array([e.generation for e in archive])
    out: dict[int, float] = {}
    for g in sorted(set(gens.tolist())):
        upto = np.flatnonzero(gens <= g)
        local = {int(j): k for k, j in enumerate(upto)}
        born = [e.individual_id for e in archive if e.generation == g]
        nov = novelty_scores(
            desc[upto], [local[row_of[i]] for i in born], cfg.novelty.k, cfg.novelty.archive
        )
        out.update(zip(born, (float(v) for v in nov), strict=True))
    return out


def rows(store_path: Path, experiment: str) -> list[dict[str, Any]]:
    """One row per condition and generation (see the module docstring)."""
    import numpy as np

    from lamarckctl.config import config_from_json
    from lamarckctl.evolve.novelty import combined_fitness
    from lamarckctl.store.api import Store

    pooled: dict[tuple[str, int], dict[str, list[float]]] = {}
    with Store.open(store_path, readonly=True) as store:
        exp = store.find_experiment(experiment)
        cfg = config_from_json(exp.config)
        for run in store.list_runs(exp.id):
            condition = f"{run.inheritance.value},{'novelty' if run.novelty else 'no-novelty'}"
            novelty = birth_novelty(store, run, cfg)
            last = -1 if run.current_generation is None else run.current_generation
            for g in range(last + 1):
                members = {e.individual_id for e in store.population(run.id, g)}
                born = [
                    r
                    for r in store.individuals(run.id, generation=g)
                    if r.status.value == "ok" and r.fitness is not None and r.id in novelty
                ]
                cell = pooled.setdefault((condition, g), {"loc": [], "nov": [], "kept": []})
                cell["loc"] += [float(r.fitness) for r in born if r.fitness is not None]
                cell["nov"] += [novelty[r.id] for r in born]
                cell["kept"] += [1.0 if r.id in members else 0.0 for r in born]
    out = []
    for (condition, g), cell in sorted(pooled.items()):
        loc = np.array(cell["loc"])
        nov = np.array(cell["nov"])
        neg = loc < 0
        comb = combined_fitness(loc, nov)
        kept = np.array(cell["kept"])
        selected = condition.endswith(",novelty")
        out.append(
            {
                "condition": condition,
                "generation": g,
                "learned": int(loc.size),
                "negative": int(neg.sum()),
                "negative_share": round(float(neg.mean()), 4) if loc.size else None,
                "rho_novelty_combined": _r(_rho(list(nov[neg]), list(comb[neg]))),
                "rho_novelty_survived": _r(_rho(list(nov[neg]), list(kept[neg])))
                if selected
                else None,
            }
        )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("store", type=Path)
    ap.add_argument("--experiment", required=True)
    ap.add_argument("--csv", type=Path, required=True, help="where the rows go")
    args = ap.parse_args(argv)
    if not args.store.exists():
        print(f"error: no store at {args.store}; pass the study's store", file=sys.stderr)
        return 2
    table = rows(args.store, args.experiment)
    with args.csv.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        w.writeheader()
        for r in table:
            w.writerow({k: "" if r[k] is None else r[k] for k in FIELDS})
    return 0


if __name__ == "__main__":
    sys.exit(main())
