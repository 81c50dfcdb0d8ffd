"""The pandas example of docs/analysis.md, run by scripts/demo.sh on the demo's Parquet export.

    .venv/bin/python scripts/frames.py TABLES      (TABLES: an experiment's export folder)

Needs the analysis extra (pandas, pyarrow), which `make demo` installs.
"""

import sys
from pathlib import Path

import pandas as pd

tables = Path(sys.argv[1])  # e.g. demo/tables/demo: `lamarckctl export -f parquet -o demo/tables`
runs = pd.read_parquet(tables / "run.parquet")
ind = pd.read_parquet(tables / "individual.parquet")
gens = pd.read_parquet(tables / "generation_stats.parquet")

# The last generation of each finished run: its population's mean fitness, per condition.
gens = gens[gens.run_id.isin(runs[runs.status == "done"].id)]
last = gens[gens.generation == gens.groupby("run_id").generation.transform("max")]
print(last.groupby("condition").mean_fitness.agg(["mean", "count"]))

# The best viable, learned body of each condition, and when it was stored (a UTC timestamp).
learned = ind[ind.viable & (ind.status == "ok")]
best = learned.loc[learned.groupby("condition").fitness.idxmax()]
print(best[["condition", "seed", "id", "fitness", "created_at"]].to_string(index=False))
