#!/bin/bash
# A real single-node Slurm on this machine, and the two sharded pipelines on it, chained by
# --dependency=afterok: submit_mc.sh (a map-generation array and its merge, a Monte Carlo
# array flying on those maps and its merge) and submit_sweep.sh (the maps of a small design
# sweep as an array, the sweep array flying on them, its merge). The merged files must equal,
# byte for byte, one unsharded run of each on the same maps. Needs root (apt, munged, slurmctld, slurmd run as
# root); installs slurm-wlm and munge when sbatch is missing. Fails, saying why, where Slurm
# cannot be started; never skips. Run from the repository root after `cargo build --release`:
#   bash scripts/slurm/local_cluster_test.sh
set -euo pipefail
say() { echo "slurm test: $*"; }
fail() { echo "slurm test FAILED: $*" >&2; exit 1; }
ROOT=$(pwd)
BIN=$ROOT/target/release
[ -x "$BIN/absrp-sweep" ] && [ -x "$BIN/absrp-map" ] || fail "build first: cargo build --release"
[ "$(id -u)" = 0 ] || fail "needs root to install and start munged, slurmctld and slurmd"
if ! command -v sbatch >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null \
        || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null; } \
        || fail "apt-get could not install slurm-wlm and munge"
fi
T=$(mktemp -d /tmp/absrp-slurm.XXXXXX)
CONF=$T/slurm.conf
export SLURM_CONF=$CONF
cleanup() {
    scontrol shutdown >/dev/null 2>&1 || true
    sleep 1
    [ -f "$T/slurmd.pid" ] && kill "$(cat "$T/slurmd.pid")" 2>/dev/null || true
    [ -f "$T/slurmctld.pid" ] && kill "$(cat "$T/slurmctld.pid")" 2>/dev/null || true
    [ -f "$T/munged.pid" ] && kill "$(cat "$T/munged.pid")" 2>/dev/null || true
}
trap cleanup EXIT
# munge: a fresh key and a daemon of our own
mkdir -p "$T/munge" /run/munge
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
munged --force --key-file="$T/munge/munge.key" --socket="$T/munge/munge.socket" \
    --pid-file="$T/munged.pid" --log-file="$T/munge/munged.log" --seed-file="$T/munge/seed" \
    || fail "munged did not start: $(tail -3 "$T/munge/munged.log" 2>/dev/null)"
HOST=$(hostname -s)
NODE=$(slurmd -C | head -1 | sed 's/ UpTime=.*//')
[ -n "$NODE" ] || fail "slurmd -C did not describe this node"
mkdir -p "$T/state" "$T/spool"
cat > "$CONF" <<CONF
ClusterName=absrp-ci
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
$NODE State=UNKNOWN
PartitionName=ci Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -c -f "$CONF" || fail "slurmctld did not start: $(tail -3 "$T/slurmctld.log" 2>/dev/null)"
slurmd -f "$CONF" || fail "slurmd did not start: $(tail -3 "$T/slurmd.log" 2>/dev/null)"
for _ in $(seq 60); do
    sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)' && break
    sleep 1
done
sinfo -h -o %t | grep -qE '^(idle|mix|alloc)' \
    || fail "the node never came up: $(sinfo 2>&1 | tail -2); $(tail -3 "$T/slurmd.log")"
say "cluster up: $(sinfo -h -o '%P %D %t %c')"
DEST=$T/run
export ABSRP_MAP=$BIN/absrp-map ABSRP_SWEEP=$BIN/absrp-sweep ABSRP_MAP_CACHE=off
RUNS=24 SHARDS=4
MC=$ROOT/data/config/mc_rocket_impulsive.toml
out=$(bash "$ROOT/scripts/slurm/submit_mc.sh" "$MC" "$RUNS" "$SHARDS" "$DEST") || fail "sbatch failed: $out"
say "$out"
# a 14-design Latin hypercube of the rocket architectures (10 maps), 3 sweep and 2 map tasks
SWEEP=$ROOT/crates/cli/tests/data/sweep_small_lhs.toml
SDEST=$T/sweep-run
out=$(bash "$ROOT/scripts/slurm/submit_sweep.sh" "$SWEEP" 3 "$SDEST" 2) || fail "sbatch failed: $out"
say "$out"
for _ in $(seq 300); do
    [ -z "$(squeue -h 2>/dev/null)" ] && break
    sleep 1
done
[ -z "$(squeue -h)" ] || fail "jobs still queued after 5 minutes: $(squeue)"
[ -f "$DEST/mc/mc_summary.json" ] || fail "no merged Monte Carlo output; job logs: $(tail -n 3 "$DEST"/*.out 2>/dev/null)"
[ -f "$SDEST/sweep/summary.csv" ] || fail "no merged sweep output; job logs: $(tail -n 3 "$SDEST"/*.out 2>/dev/null)"
[ "$(ls "$SDEST"/work | wc -l)" = 3 ] || fail "expected 3 sweep shards, found: $(ls "$SDEST"/work)"
say "merged: $(ls "$DEST/mc" | wc -l) Monte Carlo files, $(ls "$SDEST/sweep" | wc -l) sweep files; unsharded reference runs on the same maps"
"$BIN/absrp-sweep" mc --config "$MC" --runs "$RUNS" --maps "$DEST/maps" --quiet --out "$T/whole" >/dev/null
"$BIN/absrp-sweep" run --config "$SWEEP" --maps "$SDEST/maps" --quiet --out "$T/whole-sweep" >/dev/null
same() {
    [ "$(cd "$1" && ls)" = "$(cd "$2" && ls)" ] || fail "$3: the merged file names differ from one run's"
    for f in $(cd "$1" && ls); do
        cmp -s "$1/$f" "$2/$f" || fail "$3: $f differs between the Slurm pipeline and one run"
    done
}
same "$T/whole" "$DEST/mc" "Monte Carlo"
same "$T/whole-sweep" "$SDEST/sweep" "sweep"
say "passed: $(ls "$T/whole" | wc -l) Monte Carlo files ($SHARDS shards, 3 map shards) and $(ls "$T/whole-sweep" | wc -l) sweep files (3 shards, 2 map shards) identical"
