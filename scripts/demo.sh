#!/usr/bin/env bash
# `make demo`: a small real experiment end to end, with the demo preset.
#
#   scripts/demo.sh [DB]      (default DB: demo/lamarckctl.db; an old one is replaced)
#
# All four conditions (Darwinian/Lamarckian × with/without novelty), two seeds each, so that
# Welch's test has two runs per group; then the runs table, fitness at generation 0 against the
# last generation per condition, the paper's four comparisons, its figures and the HTML report
# (written next to the store), and its tables as Parquet, read back in pandas.
set -euo pipefail

DB="${1:-demo/lamarckctl.db}"
OUT="$(dirname "$DB")"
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
echo "Locomotion fitness of the population, generation 0 against the last (mean over seeds):"
"$LAMARCKCTL" --db "$DB" query -- "$(cat "$HERE/evolution.sql")"
echo
"$LAMARCKCTL" --db "$DB" stats welch
"$LAMARCKCTL" --db "$DB" plot all -o "$OUT/figures" --force >/dev/null
"$LAMARCKCTL" --db "$DB" report -o "$OUT/report" --force >/dev/null
"$LAMARCKCTL" --db "$DB" export -f parquet -o "$OUT/tables" --force >/dev/null
PYTHON="$HERE/../.venv/bin/python"
if [ -x "$PYTHON" ] && "$PYTHON" -c "import pandas, pyarrow" 2>/dev/null; then
    echo
    echo "The export in pandas (scripts/frames.py):"
    "$PYTHON" "$HERE/frames.py" "$OUT/tables/demo"
fi

echo
echo "demo finished in ${SECONDS} s"
echo "  store:   $DB (try: lamarckctl --db $DB inspect best)"
echo "  figures: $OUT/figures/"
echo "  report:  $OUT/report/index.html"
echo "  tables:  $OUT/tables/demo/ (Parquet, for pandas)"
