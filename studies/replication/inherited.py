"""What Lamarckian inheritance carried in an experiment (docs/replication.md, docs/inheritance.md).

For every offspring of a run with a Lamarckian inheritance (``lamarck`` or a mode beyond the
paper: ``lamarck-mean``, ``lamarck-best``, ``lamarck-gated``, ``lamarck-scaled``) whose donor
learned, the start of its lifetime against the Darwinian default (mean 0, σ₀, C = I):

- ``mapped_share``: the share of the child's controller parameters that have a corresponding
  donor parameter (SPEC §6: the shared blocks plus every hinge whose path signature the donor
  has); the rest start at 0;
- ``mean_abs_mu``: the mean of |μ_i| over the child's parameters (0 for a Darwinian start),
  and ``mean_abs_mu_mapped`` over the mapped ones only;
- ``sigma``: the start step size (σ₀ = 0.5 for a Darwinian start);
- ``max_abs_c_minus_i``: max |C − I| over the start covariance (0 for a Darwinian start);
- ``transferred``: whether the start differs from the default at all (``lamarck-gated``
  beyond its threshold starts from the default);
- ``distance``: the donor–child descriptor distance (what the gate and the weight read);
- ``initial_fitness`` (the inherited controller before learning) and the donor's fitness.

Reads the store only (start covariances are rebuilt from the donors' kept finals, so the
experiment's covariance retention must keep them: ``parents`` or ``all``).

    .venv/bin/python studies/replication/inherited.py STORE --experiment NAME \
        --csv OUT.csv --json OUT.json

A campaign split by seed (studies/replication/replicate.sh) writes each seed's rows with
``--csv``; the summary of all of them is read back from those files:

    .venv/bin/python studies/replication/inherited.py --from-csv SEED1.csv SEED2.csv ... \
        --json OUT.json
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import sys
from pathlib import Path


def _rows(
    store_path: Path, experiment: str, only: list[str] | None = None
) -> list[dict[str, object]]:
    import numpy as np

    from lamarckctl.body.tree import Body
    from lamarckctl.evolve.inheritance import correspondence
    from lamarckctl.store.api import Store

    store = Store.open(store_path, readonly=True)
    try:
        exp = store.find_experiment(experiment)
        # The experiment's config as the driver read it (absent keys at their defaults).
        from lamarckctl.config import config_from_json

        cfg = config_from_json(exp.config)
        jvi = cfg.episode.joint_velocity_inputs
        rule = cfg.inheritance.correspondence
        sigma0 = cfg.learning.sigma0
        rows: list[dict[str, object]] = []
        for run in store.list_runs(exp.id):
            inheritance = str(run.inheritance)
            if not inheritance.startswith("lamarck") or (only and inheritance not in only):
                continue
            condition = inheritance + "," + ("novelty" if run.novelty else "no-novelty")
            for ind in store.individuals(run.id):
                if ind.generation == 0 or ind.status != "ok":
                    continue
                link = next((lk for lk in store.parents(ind.id) if lk.donor), None)
                if link is None:
                    continue
                donor_id = link.parent_id
                donor = store.get_individual(donor_id)
                if donor.status != "ok":
                    continue
                start = store.get_cma_state(ind.id, "start")
                if start is None:
                    continue
                child_body = Body.from_json(ind.genotype)
                donor_body = Body.from_json(donor.genotype)
                idx_c, _ = correspondence(
                    child_body, donor_body, joint_velocity_inputs=jvi, rule=rule
                )
                diff = start.cov - np.eye(start.dim)
                max_diff = float(np.max(np.abs(diff)))
                transferred = bool(
                    np.any(start.mean != 0.0) or start.sigma != sigma0 or max_diff > 0.0
                )
                rows.append(
                    {
                        "condition": condition,
                        "seed": run.seed,
                        "individual": ind.id,
                        "generation": ind.generation,
                        "donor": donor_id,
                        "n_params": ind.n_params,
                        "mapped_share": len(idx_c) / ind.n_params,
                        "mean_abs_mu": float(np.mean(np.abs(start.mean))),
                        "mean_abs_mu_mapped": float(np.mean(np.abs(start.mean[idx_c]))),
                        "sigma": float(start.sigma),
                        "max_abs_c_minus_i": max_diff,
                        "transferred": transferred,
                        "distance": link.descriptor_distance,
                        "initial_fitness": ind.initial_fitness,
                        "donor_fitness": donor.fitness,
                    }
                )
        return rows
    finally:
        store.close()


#: The columns of a ``--csv`` file that are not numbers, and the one that is a boolean.
_TEXT = {"condition"}
_BOOLEAN = {"transferred"}


def _read_csv(paths: list[Path]) -> list[dict[str, object]]:
    """The rows of ``--csv`` files, typed as :func:`_rows` gives them (an empty field: None)."""
    rows: list[dict[str, object]] = []
    for path in paths:
        with path.open(newline="") as fh:
            for raw in csv.DictReader(fh):
                row: dict[str, object] = {}
                for key, text in raw.items():
                    if key in _TEXT:
                        row[key] = text
                    elif key in _BOOLEAN:
                        row[key] = text == "True"
                    else:
                        row[key] = None if text == "" else float(text)
                rows.append(row)
    return rows


def _summary(rows: list[dict[str, object]]) -> dict[str, object]:
    out: dict[str, object] = {}
    for condition in sorted({str(r["condition"]) for r in rows}):
        mine = [r for r in rows if r["condition"] == condition]
        cond: dict[str, object] = {
            "offspring": len(mine),
            "transferred": sum(bool(r["transferred"]) for r in mine),
        }
        for key in (
            "mapped_share",
            "mean_abs_mu",
            "mean_abs_mu_mapped",
            "sigma",
            "max_abs_c_minus_i",
            "initial_fitness",
        ):
            values = [float(r[key]) for r in mine if r[key] is not None]  # type: ignore[arg-type]
            values = [v for v in values if math.isfinite(v)]
            cond[key] = {
                "mean": statistics.fmean(values) if values else None,
                "median": statistics.median(values) if values else None,
                "min": min(values) if values else None,
                "max": max(values) if values else None,
            }
        out[condition] = cond
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("store", type=Path, nargs="?")
    ap.add_argument("--experiment")
    ap.add_argument(
        "--from-csv",
        type=Path,
        nargs="+",
        metavar="CSV",
        help="summarise the rows of these --csv files instead of reading a store",
    )
    ap.add_argument(
        "--inheritance",
        action="append",
        help="only runs of this inheritance (repeatable; default: every Lamarckian one)",
    )
    ap.add_argument("--csv", type=Path, help="one row per inherited start")
    ap.add_argument("--json", type=Path, help="the summary per condition")
    args = ap.parse_args(argv)
    if args.from_csv:
        if args.store is not None:
            print("error: give a STORE or --from-csv, not both", file=sys.stderr)
            return 2
        missing = [p for p in args.from_csv if not p.exists()]
        if missing:
            print(f"error: no file {missing[0]}", file=sys.stderr)
            return 2
        rows = _read_csv(args.from_csv)
    elif args.store is None or args.experiment is None:
        print("error: give a STORE and --experiment NAME (or --from-csv FILES)", file=sys.stderr)
        return 2
    elif not args.store.exists():
        print(f"error: no store at {args.store}", file=sys.stderr)
        return 2
    else:
        rows = _rows(args.store, args.experiment, args.inheritance)
    if args.csv:
        with args.csv.open("w", newline="") as fh:
            if rows:
                w = csv.DictWriter(fh, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)
    summary = _summary(rows)
    text = json.dumps(summary, indent=2)
    if args.json:
        args.json.write_text(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
