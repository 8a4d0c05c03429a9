#!/bin/bash
# The propulsion maps a design sweep needs, every N-th O/F value per array task, all into one
# directory ($SWEEP_MAPS) that the sweep array reads with --maps. Measured on a 2-core machine:
# one map (mean model, default grid) takes 0.07 s, 110 kB of disk and
# 7 MB of memory on 1 core; the 200 maps of sweep_lhs.toml take 7 s on 2 cores.
#SBATCH --job-name=absrp-sweep-maps
#SBATCH --cpus-per-task=1
#SBATCH --mem=256M
#SBATCH --time=00:30:00
#SBATCH --output=absrp-sweep-maps-%A_%a.out
set -euo pipefail
: "${CONFIG:?set CONFIG to a sweep config}" "${SWEEP_MAPS:?set SWEEP_MAPS to the map directory}"
BIN=${ABSRP_SWEEP:-absrp-sweep}
exec "$BIN" maps --config "$CONFIG" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet --out "$SWEEP_MAPS"
