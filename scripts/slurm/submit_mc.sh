#!/bin/bash
# The whole pipeline on a Slurm cluster: map generation as an array, its merge, the Monte
# Carlo array flying on those maps, and the Monte Carlo merge, each step chained with
# --dependency=afterok so a failed shard stops what depends on it.
#   scripts/slurm/submit_mc.sh data/config/mc_absrp_only.toml 1000 8 out/mc-cluster
set -euo pipefail
CONFIG=${1:?mc config}; RUNS=${2:-1000}; SHARDS=${3:-8}; DEST=${4:-out/mc-cluster}
HERE=$(cd "$(dirname "$0")" && pwd)
DEST=$(mkdir -p "$DEST" && cd "$DEST" && pwd)
WORK=$DEST/work
MAPS_CONFIG=${MAPS_CONFIG:-$HERE/../../data/config/maps.toml}
common="--parsable --chdir=$DEST"
maps=$(sbatch $common --array=1-3 --export=ALL,MAPS_CONFIG="$MAPS_CONFIG",WORK="$WORK" "$HERE/maps_array.sbatch")
maps_merge=$(sbatch $common --dependency=afterok:"$maps" --export=ALL,WORK="$WORK",MAPS_OUT="$DEST/maps" "$HERE/maps_merge.sbatch")
mc=$(sbatch $common --dependency=afterok:"$maps_merge" --array=1-"$SHARDS" \
    --export=ALL,CONFIG="$(realpath "$CONFIG")",RUNS="$RUNS",WORK="$WORK",MC_MAPS="$DEST/maps" "$HERE/mc_array.sbatch")
merge=$(sbatch $common --dependency=afterok:"$mc" --export=ALL,WORK="$WORK",OUT="$DEST/mc" "$HERE/merge.sbatch")
echo "submitted: maps $maps, maps merge $maps_merge, mc $mc, mc merge $merge -> $DEST/mc"
