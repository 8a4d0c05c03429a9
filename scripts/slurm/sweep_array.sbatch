#!/bin/bash
# One shard of a design sweep per array task: every N-th design of the config (absrp-sweep
# reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT itself), flown on the maps of
# sweep_maps.sbatch. Submit with submit_sweep.sh, or by hand:
#   sbatch --array=1-16 --export=ALL,CONFIG=$PWD/data/config/sweep_lhs.toml,WORK=$PWD/out/sweep-shards,SWEEP_MAPS=$PWD/out/sweep-maps sweep_array.sbatch
# Measured on a 2-core machine, 1 core: 5 designs of sweep_lhs.toml (shard 1/48) take 26 s and
# 14 MB, so the 240-design LHS in 16 tasks is ~80 s per task.
#SBATCH --job-name=absrp-sweep
#SBATCH --cpus-per-task=1
#SBATCH --mem=512M
#SBATCH --time=01:00:00
#SBATCH --output=absrp-sweep-%A_%a.out
set -euo pipefail
: "${CONFIG:?set CONFIG to a sweep config}" "${WORK:?set WORK to the shard root directory}"
BIN=${ABSRP_SWEEP:-absrp-sweep}
exec "$BIN" run --config "$CONFIG" ${SWEEP_MAPS:+--maps "$SWEEP_MAPS"} \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet --out "$WORK/shard-$SLURM_ARRAY_TASK_ID"
