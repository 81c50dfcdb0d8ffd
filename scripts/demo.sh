#!/usr/bin/env bash
# `make demo`: a small real experiment end to end, with the demo preset.
#
#   scripts/demo.sh [DB]      (default DB: demo/lamarckctl.db; an old one is replaced)
#
# All four conditions (Darwinian/Lamarckian × with/without novelty), two seeds each, so that
# Welch's test has two runs per group; then the runs table and the paper's four comparisons.
set -euo pipefail

DB="${1:-demo/lamarckctl.db}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
LAMARCKCTL="${LAMARCKCTL:-$HERE/../.venv/bin/lamarckctl}"
if [ ! -x "$LAMARCKCTL" ]; then
    LAMARCKCTL="lamarckctl"
fi

mkdir -p "$(dirname "$DB")"
rm -f "$DB" "$DB-wal" "$DB-shm"
SECONDS=0

"$LAMARCKCTL" --db "$DB" init --preset demo
"$LAMARCKCTL" --db "$DB" run --conditions all --seeds 1-2 --preset demo
echo
"$LAMARCKCTL" --db "$DB" inspect runs
echo
"$LAMARCKCTL" --db "$DB" stats welch

echo
echo "demo finished in ${SECONDS} s; the store is $DB (try: lamarckctl --db $DB inspect best)"
