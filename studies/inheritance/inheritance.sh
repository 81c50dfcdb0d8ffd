#!/usr/bin/env bash
# The inheritance-modes study (docs/inheritance.md): `lamarck` and the four modes beyond the
# paper with novelty, `lamarck-mean` without, and the baselines `darwin` with novelty and
# `lamarck` without, at the `replication` preset, all in one store on one machine, so that every
# comparison is paired by seed. Then its results as small files for the repository.
#
#   studies/inheritance/inheritance.sh [DB] [SEEDS] [OUT]
#
#   DB     the study's own store (default: inheritance/lamarckctl.db), created when missing;
#          rerunning the script on it continues the study (it is first upgraded to this
#          lamarckctl's revision)
#   SEEDS  the seeds, a space-separated list (default: 1 2 3)
#   OUT    where the results go (default: docs/inheritance)
#
# PRESET and EXPERIMENT (environment; default: replication) name the preset and the experiment,
# for trying the script on a small store; BASELINE (default: docs/replication/runs.csv) is the
# replication campaign's rows, compared with the study's runs of the same conditions and seeds.
#
# The seeds run one after another (the eight conditions of a seed at a time), so an interrupted
# study holds whole seeds. When every run is done it writes OUT/runs.csv (one row per run of
# the experiment: condition, seed, final mean and max locomotion fitness), OUT/summary.json
# (`stats summary --json` over the study's conditions), OUT/offspring.csv (every offspring with
# its donor distance, initial and learned fitness), OUT/inherited.json (what the starts
# carried), OUT/novelty_sign.csv (negative locomotion fitness per generation and what novelty
# then rewards), OUT/machine.json (this machine's floating-point fingerprint: the rows reproduce bit
# for bit where it matches) and the figures.
set -euo pipefail

DB="${1:-inheritance/lamarckctl.db}"
SEEDS="${2:-1 2 3}"
OUT="${3:-docs/inheritance}"
PRESET="${PRESET:-replication}"
EXPERIMENT="${EXPERIMENT:-replication}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=tools.sh
source "$HERE/../replication/tools.sh"
BASELINE="${BASELINE:-$HERE/../../docs/replication/runs.csv}"

mkdir -p "$(dirname "$DB")" "$OUT"
if [ -e "$DB" ]; then
    L db upgrade
else
    L init --preset "$PRESET" --name "$EXPERIMENT"
fi
# The study's conditions, its baselines included: the replication campaign's rows of the same
# seeds are the same runs only on a machine with the same floating-point arithmetic
# (docs/reproducing.md), so the baselines run here too. SHOWN is their order in the figures
# and the summary.
NEW=(--conditions modes,novelty --conditions lamarck-mean,no-novelty
     --conditions lamarck,novelty --conditions darwin,novelty --conditions lamarck,no-novelty)
SHOWN=(--conditions darwin,novelty --conditions lamarck,novelty --conditions modes,novelty
       --conditions lamarck,no-novelty --conditions lamarck-mean,no-novelty)
SECONDS=0
for seed in $SEEDS; do
    L run "${NEW[@]}" --seed "$seed" --preset "$PRESET" --experiment "$EXPERIMENT"
done
echo "inheritance study: this call ran ${SECONDS} s" >&2

L query --csv --param experiment="$EXPERIMENT" --param paper_only=0 \
    -- "$(cat "$HERE/../replication/runs.sql")" > "$OUT/runs.csv"
L stats summary --experiment "$EXPERIMENT" "${SHOWN[@]}" --json > "$OUT/summary.json"
L query --csv --param experiment="$EXPERIMENT" -- "$(cat "$HERE/offspring.sql")" \
    > "$OUT/offspring.csv"
"$PYTHON" "$HERE/../replication/inherited.py" "$DB" --experiment "$EXPERIMENT" --json "$OUT/inherited.json"
"$PYTHON" "$HERE/../replication/novelty_sign.py" "$DB" --experiment "$EXPERIMENT" --csv "$OUT/novelty_sign.csv"
L fingerprint --json > "$OUT/machine.json"
for figure in fitness initial; do
    L plot "$figure" --experiment "$EXPERIMENT" "${SHOWN[@]}" -o "$OUT" --force >/dev/null
done
PYTHONPATH="$HERE/../..${PYTHONPATH:+:$PYTHONPATH}" "$PYTHON" -m studies.inheritance.tables "$OUT" --figures --baseline "$BASELINE"
echo "wrote $OUT/runs.csv, $OUT/summary.json, $OUT/offspring.csv, $OUT/inherited.json," \
    "$OUT/machine.json and the figures" >&2
