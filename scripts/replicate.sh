#!/usr/bin/env bash
# The replication campaign (docs/replication.md): all four conditions × SEEDS seeds at the
# `replication` preset, then its results as small files for the repository.
#
#   scripts/replicate.sh [DB] [SEEDS] [OUT]
#
#   DB     the store (default: replication/lamarckctl.db); kept between calls
#   SEEDS  a seed range (default: 1-5)
#   OUT    where the results go (default: docs/replication)
#
# PRESET (default: replication) and EXPERIMENT (default: the preset's name) choose another
# preset at the same counts: scripts/replicate-code.sh runs `replication-code` this way.
#
# Rerunning the script continues the campaign where it stopped: `run` continues interrupted
# runs of the same seeds and skips finished ones, so a killed campaign loses only the lifetimes
# in flight. When every run is done it writes OUT/runs.csv (one row per run), OUT/summary.json
# (`stats summary --json` with the paired tests), OUT/costs.json, OUT/nonviable.csv (the share
# of non-viable bodies per condition and generation), OUT/novelty_sign.csv (the share of
# negative locomotion fitness per generation and what novelty then rewards),
# OUT/inherited.json (what Lamarckian
# children started from), OUT/machine.json (this machine's floating-point fingerprint: the rows
# reproduce bit for bit where it matches) and the paper's figures.
set -euo pipefail

DB="${1:-replication/lamarckctl.db}"
SEEDS="${2:-1-5}"
OUT="${3:-docs/replication}"
PRESET="${PRESET:-replication}"
EXPERIMENT="${EXPERIMENT:-$PRESET}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=tools.sh
source "$HERE/tools.sh"

mkdir -p "$(dirname "$DB")" "$OUT"
if [ ! -e "$DB" ]; then
    L init --preset "$PRESET" --name "$EXPERIMENT"
fi
SECONDS=0
L run --conditions all --seeds "$SEEDS" --preset "$PRESET" --experiment "$EXPERIMENT"
echo "campaign: this call ran ${SECONDS} s" >&2

L query --csv --param experiment="$EXPERIMENT" --param paper_only=1 \
    -- "$(cat "$HERE/runs.sql")" > "$OUT/runs.csv"
L stats summary --experiment "$EXPERIMENT" --conditions all --json > "$OUT/summary.json"
L query --json --param experiment="$EXPERIMENT" -- "$(cat "$HERE/costs.sql")" > "$OUT/costs.json"
L query --csv --param experiment="$EXPERIMENT" -- "$(cat "$HERE/nonviable.sql")" > "$OUT/nonviable.csv"
"$PYTHON" "$HERE/inherited.py" "$DB" --experiment "$EXPERIMENT" --inheritance lamarck \
    --json "$OUT/inherited.json"
"$PYTHON" "$HERE/novelty_sign.py" "$DB" --experiment "$EXPERIMENT" --csv "$OUT/novelty_sign.csv"
L fingerprint --json > "$OUT/machine.json"
L plot all --experiment "$EXPERIMENT" --conditions all -o "$OUT" --force >/dev/null
echo "wrote $OUT/runs.csv, $OUT/summary.json, $OUT/costs.json and the figures" >&2
