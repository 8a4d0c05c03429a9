#!/bin/bash
# Join the shards of an array job (mc_array.sbatch or sweep_array.sbatch) into the files one
# unsharded run writes; `absrp-sweep merge` tells the kind from the shards' shard.json. Chained
# with --dependency=afterok:<array job id>, so it starts only when every shard succeeded.
# Measured on a 2-core machine: merging 3 shards of a 14-design sweep takes 0.2 s and 13 MB.
#SBATCH --job-name=absrp-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=512M
#SBATCH --time=00:10:00
#SBATCH --output=absrp-merge-%j.out
set -euo pipefail
: "${WORK:?set WORK to the shard root directory}" "${OUT:?set OUT to the merged output directory}"
BIN=${ABSRP_SWEEP:-absrp-sweep}
exec "$BIN" merge "$WORK"/shard-* --out "$OUT"
