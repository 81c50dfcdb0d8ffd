#!/usr/bin/env bash
# The replication under the authors' code's rules (SPEC §12.1, docs/reproducing.md): the
# paper's four conditions at `--preset replication-code`, one seed at a time, with the same
# outputs as the paper-text campaign (scripts/replicate.sh) in their own folder — compared with
# it, never pooled.
#
#   scripts/replicate-code.sh [DB] [SEEDS] [OUT]
#
#   DB     the store (default: replication-code/lamarckctl.db); kept between calls
#   SEEDS  seeds, space-separated (default: "1 2 3 4 5")
#   OUT    where the results go (default: docs/replication-code)
#
# After every seed the files in OUT cover every finished seed, so each seed's rows can be
# committed as it finishes and the campaign survives a new machine (rerun the script with the
# remaining seeds; finished runs are skipped, interrupted ones continue). The tables:
#   .venv/bin/python scripts/replication_tables.py OUT
set -euo pipefail

DB="${1:-replication-code/lamarckctl.db}"
SEEDS="${2:-1 2 3 4 5}"
OUT="${3:-docs/replication-code}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

for seed in $SEEDS; do
    PRESET=replication-code EXPERIMENT=replication-code "$HERE/replicate.sh" "$DB" "$seed" "$OUT"
    echo "replication-code: seed $seed finished; its rows are in $OUT" >&2
done
