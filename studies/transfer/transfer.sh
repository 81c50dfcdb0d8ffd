#!/usr/bin/env bash
# The transfer study (docs/transfer.md): 40 donors × 4 children at the replication budget, on
# two worker processes, then its tables. Rerunning it continues where it stopped (donors whose
# file exists are not computed again) and gives the same rows.
#
#   studies/transfer/transfer.sh [OUT] [DONORS]
#
#   OUT     the campaign's folder (default: docs/transfer); its donors/dNNN.csv are written as
#           each donor ends
#   DONORS  donors 0..DONORS-1 (default: 40)
#
# WORKERS (default 2) sets the worker processes, PRESET (default replication) the budgets (`test`
# tries the script in seconds per lifetime); COMMIT=1 commits each donor's files as it ends
# (`git add OUT && git commit`), so an interrupted campaign has committed every finished donor.
# Run it at low priority on a shared machine: `nice -n 19 studies/transfer/transfer.sh`.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
OUT="${1:-docs/transfer}"
DONORS="${2:-40}"
WORKERS="${WORKERS:-2}"
PRESET="${PRESET:-replication}"
PYTHON="${PYTHON:-$ROOT/.venv/bin/python}"
if [ ! -x "$PYTHON" ]; then
    PYTHON="python3"
fi
export PYTHONPATH="$ROOT${PYTHONPATH:+:$PYTHONPATH}"

HOOK=()
if [ "${COMMIT:-0}" = "1" ]; then
    # shellcheck disable=SC2016  # expanded by the hook's shell, per donor
    HOOK=(--on-donor 'git add "$(dirname "$(dirname "$TRANSFER_FILE")")" &&
        git commit -q -m "transfer study: donor $TRANSFER_DONOR" -- "$(dirname "$(dirname "$TRANSFER_FILE")")"')
fi
SECONDS=0
"$PYTHON" -m studies.transfer.campaign "$OUT" --donors "$DONORS" --workers "$WORKERS" \
    --preset "$PRESET" "${HOOK[@]}"
echo "transfer study: this call ran ${SECONDS} s" >&2
if [ "$OUT" = "docs/transfer" ] || [ "$OUT" = "$ROOT/docs/transfer" ]; then
    "$PYTHON" -m studies.transfer.tables "$OUT" --figures --update "$ROOT/docs/transfer.md"
else
    "$PYTHON" -m studies.transfer.tables "$OUT" --figures
fi
