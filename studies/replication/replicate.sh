#!/usr/bin/env bash
# The replication campaign (docs/replication.md): all four conditions × SEEDS seeds at the
# `replication` preset, one store per seed, then its results as small files for the repository.
#
#   studies/replication/replicate.sh [STORES] [SEEDS] [OUT]
#
#   STORES  a folder for the campaign's stores, one per seed (default: replication/); kept
#           between calls, never committed
#   SEEDS   the seeds: a range, a list or both (default: 1-5): "1-5", "4", "2,4-5", "1 3"
#   OUT     where the results go (default: docs/replication)
#
# PRESET (default: replication) and EXPERIMENT (default: the preset's name) choose another
# preset at the same counts: studies/replication/replicate-code.sh runs `replication-code` this way.
# CONFIG, a TOML file whose keys override the preset's (`lamarckctl init --config`), makes an
# ablation: one rule changed against the preset, in an experiment (and OUT) of its own.
#
# Split by seed, so that a campaign can go on on another machine, or in another session that
# has only the repository: each seed runs in a store of its own (STORES/seed-N.db), and when
# its four runs are done its files go into OUT/seeds/seed-N/:
#   EXPERIMENT/*.csv  the store's export (`lamarckctl export`: every genotype, fitness, novelty
#                     score, parent link and population, and the arithmetic of each worker)
#   inherited.csv     what each Lamarckian child started from (read from the CMA states, which
#                     the export leaves out)
#   machine.json      the floating-point fingerprint of the machine that computed the seed
# With COMMIT=1 each seed's folder is committed the moment it is written (one a kill left
# uncommitted, on the next call). A seed whose folder exists is not run again. Rerunning the
# script continues a seed where it stopped (`run` continues interrupted runs and skips
# finished ones), so a kill loses only the lifetimes in flight.
#
# Then, from every seed folder in OUT/seeds/ (this call's and earlier ones'), the study's files:
# the seeds' exports imported into one analysis store (STORES/analysis.db, made anew with
# `lamarckctl db import`) give OUT/runs.csv (one row per run), OUT/summary.json (`stats summary
# --json` with the paired tests), OUT/costs.json, OUT/nonviable.csv (the share of non-viable
# bodies per condition and generation), OUT/novelty_sign.csv (the share of negative locomotion
# fitness per generation and what novelty then rewards) and the paper's figures;
# OUT/inherited.json summarises the seeds' inherited.csv; OUT/machine.json is the seeds'
# fingerprint (the rows reproduce bit for bit where it matches; the script says so when the
# seeds were computed with different arithmetic).
set -euo pipefail

STORES="${1:-replication}"
SEEDS="${2:-1-5}"
OUT="${3:-docs/replication}"
PRESET="${PRESET:-replication}"
EXPERIMENT="${EXPERIMENT:-$PRESET}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
CONFIG_ARGS=()
if [ -n "${CONFIG:-}" ]; then
    if [ ! -f "$CONFIG" ]; then
        echo "error: CONFIG: $CONFIG is not a file (give a TOML config file, or leave CONFIG unset)" >&2
        exit 2
    fi
    if [ "$EXPERIMENT" = "$PRESET" ]; then
        echo "error: CONFIG changes the $PRESET preset's rules: give the campaign an" \
            "EXPERIMENT name (and an OUT folder) of its own" >&2
        exit 2
    fi
    CONFIG_ARGS=(--config "$CONFIG")
fi
DB=""
# shellcheck source=tools.sh
source "$HERE/tools.sh"

# "2,4-5" or "1 3" or "1-5" -> one seed per line
seeds() {
    local part lo hi
    for part in ${1//,/ }; do
        if [[ "$part" =~ ^([0-9]+)-([0-9]+)$ ]]; then
            lo="$((10#${BASH_REMATCH[1]}))" hi="$((10#${BASH_REMATCH[2]}))"
            if ((lo > hi)); then
                echo "error: SEEDS: $part runs backwards; give LOW-HIGH" >&2
                exit 2
            fi
            seq "$lo" "$hi"
        elif [[ "$part" =~ ^[0-9]+$ ]]; then
            part="${part#"${part%%[!0]*}"}" # 07 is seed 7, in seed-7/
            echo "${part:-0}"
        else
            echo "error: SEEDS: $part is not a seed or a range (give e.g. 1-5, 4 or 2,4-5)" >&2
            exit 2
        fi
    done
}
SEED_LIST="$(seeds "$SEEDS")"

# With COMMIT=1, a seed folder not committed yet (a kill between its move and its commit).
commit_seed() {
    local changes
    [ "${COMMIT:-0}" = "1" ] || return 0
    changes="$(git status --porcelain -- "$1")" # outside a repository: the script stops here
    [ -n "$changes" ] || return 0
    git add -- "$1"
    git commit -q -m "$EXPERIMENT campaign: seed $2" -- "$1"
}

mkdir -p "$STORES" "$OUT/seeds"
for seed in $SEED_LIST; do
    FOLDER="$OUT/seeds/seed-$seed"
    if [ -e "$FOLDER/$EXPERIMENT/run.csv" ]; then
        echo "campaign: seed $seed is in $FOLDER already; not run again" >&2
        commit_seed "$FOLDER" "$seed"
        continue
    fi
    if [ -e "$FOLDER" ]; then # mv would put the new folder inside it
        shopt -s nullglob
        OTHERS=("$FOLDER"/*/run.csv)
        shopt -u nullglob
        if [ "${#OTHERS[@]}" -gt 0 ]; then
            echo "error: $FOLDER holds another experiment's export ($(basename \
                "$(dirname "${OTHERS[0]}")")), not $EXPERIMENT's: give this campaign an OUT" \
                "folder of its own" >&2
        else
            echo "error: $FOLDER exists but has no $EXPERIMENT/run.csv; remove it to run" \
                "seed $seed again" >&2
        fi
        exit 1
    fi
    DB="$STORES/seed-$seed.db"
    if [ ! -e "$DB" ]; then
        L init --preset "$PRESET" ${CONFIG_ARGS[@]+"${CONFIG_ARGS[@]}"} --name "$EXPERIMENT"
    fi
    SECONDS=0
    L run --conditions all --seeds "$seed" --preset "$PRESET" ${CONFIG_ARGS[@]+"${CONFIG_ARGS[@]}"} \
        --experiment "$EXPERIMENT"
    echo "campaign: seed $seed: this call ran ${SECONDS} s" >&2
    pending="$(L query --csv --param experiment="$EXPERIMENT" -- \
        "SELECT COUNT(*) AS n FROM run AS r JOIN experiment AS e ON e.id = r.experiment_id
         WHERE e.name = :experiment AND r.status != 'done'" | tail -n 1)"
    if [ "$pending" != "0" ]; then
        echo "error: seed $seed: $pending runs of $DB are not done (\`lamarckctl --db $DB" \
            "inspect runs\` says why); rerun the script to continue them" >&2
        exit 1
    fi
    # Written beside the folder and moved into place whole: a folder that exists is complete.
    PART="$OUT/seeds/.seed-$seed.partial"
    rm -rf "$PART"
    mkdir -p "$PART"
    L export -o "$PART" --experiment "$EXPERIMENT" >/dev/null
    "$PYTHON" "$HERE/inherited.py" "$DB" --experiment "$EXPERIMENT" --csv "$PART/inherited.csv" \
        --json /dev/null
    L fingerprint --json > "$PART/machine.json"
    mv "$PART" "$FOLDER"
    echo "campaign: seed $seed done; its files are in $FOLDER" >&2
    commit_seed "$FOLDER" "$seed"
done

# The study's files, from every seed folder there is.
shopt -s nullglob
EXPORTS=("$OUT"/seeds/seed-*/"$EXPERIMENT")
INHERITED=("$OUT"/seeds/seed-*/inherited.csv)
MACHINES=("$OUT"/seeds/seed-*/machine.json)
shopt -u nullglob
if [ "${#EXPORTS[@]}" -eq 0 ] || [ "${#MACHINES[@]}" -ne "${#EXPORTS[@]}" ]; then
    echo "error: $OUT/seeds/ holds ${#EXPORTS[@]} seed exports and ${#MACHINES[@]}" \
        "machine.json files; each seed folder needs both (none yet: nothing to tabulate)" >&2
    exit 1
fi
DB="$STORES/analysis.db"
rm -f "$DB" "$DB-wal" "$DB-shm"
L db import "${EXPORTS[@]}" >/dev/null

L query --csv --param experiment="$EXPERIMENT" --param paper_only=1 \
    -- "$(cat "$HERE/runs.sql")" > "$OUT/runs.csv"
L stats summary --experiment "$EXPERIMENT" --conditions all --json > "$OUT/summary.json"
L query --json --param experiment="$EXPERIMENT" -- "$(cat "$HERE/costs.sql")" > "$OUT/costs.json"
L query --csv --param experiment="$EXPERIMENT" -- "$(cat "$HERE/nonviable.sql")" > "$OUT/nonviable.csv"
"$PYTHON" "$HERE/inherited.py" --from-csv "${INHERITED[@]}" --json "$OUT/inherited.json"
"$PYTHON" "$HERE/novelty_sign.py" "$DB" --experiment "$EXPERIMENT" --csv "$OUT/novelty_sign.csv"
"$PYTHON" - "$OUT/machine.json" "${MACHINES[@]}" <<'EOF'
import json, sys
out, *paths = sys.argv[1:]
prints = [json.load(open(p)) for p in paths]
keys = sorted({p["key"] for p in prints})
json.dump(prints[0], open(out, "w"), indent=2)
open(out, "a").write("\n")
if len(keys) > 1:
    print(f"warning: the seeds were computed with {len(keys)} arithmetics ({', '.join(keys)}): "
          f"{out} is the first's; each seed's own is in its folder", file=sys.stderr)
EOF
L plot all --experiment "$EXPERIMENT" --conditions all -o "$OUT" --force >/dev/null
echo "wrote $OUT/runs.csv, $OUT/summary.json, $OUT/costs.json and the figures from" \
    "${#EXPORTS[@]} seeds" >&2
