#!/bin/bash
# A design sweep on a Slurm cluster: its maps as an array (every N-th O/F into one directory),
# the sweep array flying on those maps, and the merge, each step chained with
# --dependency=afterok so a failed task stops what depends on it.
#   scripts/slurm/submit_sweep.sh data/config/sweep_lhs.toml 16 out/sweep-cluster [MAP_TASKS]
set -euo pipefail
CONFIG=${1:?sweep config}; SHARDS=${2:-16}; DEST=${3:-out/sweep-cluster}; MAP_TASKS=${4:-4}
HERE=$(cd "$(dirname "$0")" && pwd)
DEST=$(mkdir -p "$DEST" && cd "$DEST" && pwd)
CONFIG=$(realpath "$CONFIG")
WORK=$DEST/work
common="--parsable --chdir=$DEST"
maps=$(sbatch $common --array=1-"$MAP_TASKS" \
    --export=ALL,CONFIG="$CONFIG",SWEEP_MAPS="$DEST/maps" "$HERE/sweep_maps.sbatch")
sweep=$(sbatch $common --dependency=afterok:"$maps" --array=1-"$SHARDS" \
    --export=ALL,CONFIG="$CONFIG",WORK="$WORK",SWEEP_MAPS="$DEST/maps" "$HERE/sweep_array.sbatch")
merge=$(sbatch $common --dependency=afterok:"$sweep" --export=ALL,WORK="$WORK",OUT="$DEST/sweep" "$HERE/merge.sbatch")
echo "submitted: maps $maps, sweep $sweep, merge $merge -> $DEST/sweep"
