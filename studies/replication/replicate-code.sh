#!/usr/bin/env bash
# The replication under the authors' code's rules (SPEC §12.1, docs/reproducing.md): the
# paper's four conditions at `--preset replication-code`, with the same outputs as the
# paper-text campaign (studies/replication/replicate.sh) in their own folder — compared with it, never
# pooled.
#
#   studies/replication/replicate-code.sh [STORES] [SEEDS] [OUT]
#
#   STORES  a folder for the campaign's stores, one per seed (default: replication-code/)
#   SEEDS   the seeds (default: 1-5; as replicate.sh: "1-5", "4", "2,4-5")
#   OUT     where the results go (default: docs/replication-code)
#
# Split by seed as replicate.sh is: each finished seed's files go into OUT/seeds/seed-N/ (with
# COMMIT=1, committed as it ends), a seed whose folder exists is not run again, and the files
# in OUT cover every seed folder there is, so the campaign survives a new machine. CONFIG and
# EXPERIMENT make an ablation (one rule set back, see replicate.sh), e.g. the first candidate:
#   CONFIG=studies/replication/first-mean.toml EXPERIMENT=replication-code-first-mean \
#       studies/replication/replicate-code.sh STORES 1-5 docs/replication-code-first-mean
# The tables:
#   .venv/bin/python -m studies.replication.tables OUT
set -euo pipefail

STORES="${1:-replication-code}"
SEEDS="${2:-1-5}"
OUT="${3:-docs/replication-code}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

PRESET=replication-code EXPERIMENT="${EXPERIMENT:-replication-code}" "$HERE/replicate.sh" "$STORES" "$SEEDS" "$OUT"
