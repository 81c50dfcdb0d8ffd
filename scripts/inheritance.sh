#!/usr/bin/env bash
# The inheritance-modes study (docs/inheritance.md): the four modes beyond the paper with
# novelty, and `lamarck-mean` without, added to the replication experiment's store at the
# `replication` preset, so that every comparison is paired by seed with the replication's own
# `lamarck` and `darwin` runs. Then its results as small files for the repository.
#
#   scripts/inheritance.sh [DB] [SEEDS] [OUT]
#
#   DB     the replication campaign's store (default: replication/lamarckctl.db), after
#          scripts/replicate.sh has finished with it; upgraded to this lamarckctl's revision
#   SEEDS  the seeds, a space-separated list (default: 1 2 3 4 5)
#   OUT    where the results go (default: docs/inheritance)
#
# PRESET and EXPERIMENT (environment; default: replication) name the preset and the experiment,
# for trying the script on a small store.
#
# The seeds run one after another (the five new conditions of a seed at a time), so an
# interrupted study holds whole seeds; rerunning the script continues it where it stopped. When
# every run is done it writes OUT/runs.csv (one row per run of the experiment: condition, seed,
# final mean and max locomotion fitness), OUT/summary.json (`stats summary --json` over the
# study's conditions), OUT/offspring.csv (every offspring with its donor distance, initial and
# learned fitness), OUT/inherited.json (what the starts carried) and the figures.
set -euo pipefail

DB="${1:-replication/lamarckctl.db}"
SEEDS="${2:-1 2 3 4 5}"
OUT="${3:-docs/inheritance}"
PRESET="${PRESET:-replication}"
EXPERIMENT="${EXPERIMENT:-replication}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=tools.sh
source "$HERE/tools.sh"

if [ ! -e "$DB" ]; then
    echo "error: no store at $DB; run scripts/replicate.sh first (the study reuses its runs)" >&2
    exit 2
fi
mkdir -p "$OUT"
L db upgrade
# The study's conditions; the baselines (lamarck and darwin, both objectives) are the
# replication campaign's runs of the same seeds.
NEW=(--conditions modes,novelty --conditions lamarck-mean,no-novelty)
SHOWN=(--conditions lamarck,novelty --conditions darwin,novelty --conditions modes,novelty
       --conditions lamarck,no-novelty --conditions lamarck-mean,no-novelty)
SECONDS=0
for seed in $SEEDS; do
    L run "${NEW[@]}" --seed "$seed" --preset "$PRESET" --experiment "$EXPERIMENT"
done
echo "inheritance study: this call ran ${SECONDS} s" >&2

L query --csv --param experiment="$EXPERIMENT" --param paper_only=0 \
    -- "$(cat "$HERE/runs.sql")" > "$OUT/runs.csv"
L stats summary --experiment "$EXPERIMENT" "${SHOWN[@]}" --json > "$OUT/summary.json"
L query --csv --param experiment="$EXPERIMENT" -- "$(cat "$HERE/offspring.sql")" \
    > "$OUT/offspring.csv"
"$PYTHON" "$HERE/inherited.py" "$DB" --experiment "$EXPERIMENT" --json "$OUT/inherited.json"
for figure in fitness initial; do
    L plot "$figure" --experiment "$EXPERIMENT" "${SHOWN[@]}" -o "$OUT" --force >/dev/null
done
"$PYTHON" "$HERE/inheritance_tables.py" "$OUT" --figures
echo "wrote $OUT/runs.csv, $OUT/summary.json, $OUT/offspring.csv, $OUT/inherited.json" \
    "and the figures" >&2
