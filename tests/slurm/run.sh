#!/usr/bin/env bash
# A real test of `despin slurm` under a real Slurm (not a mock of sbatch).
#
# Installs Debian's slurm-wlm and munge where they are missing, starts
# munged, slurmctld and slurmd as a one-node cluster on this machine (all
# state, sockets and logs in a temporary directory; no cgroups, no
# accounting), then:
#   1. submits a 3-task campaign with `despin slurm --submit` and checks that
#      the merged runs.arrow is byte-identical to an unsharded local run;
#   2. submits it again into a fresh directory, cancels one task in the
#      middle with scancel, resubmits, and checks the result is again
#      identical and that the finished shards were not computed twice.
# Stops every daemon it started, by the process ids it recorded.
# Where the packages cannot be installed it says so and fails.
#
# Usage: tests/slurm/run.sh   (after `cargo build --release`)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DESPIN=${DESPIN:-$ROOT/target/release/despin}
TIMEOUT=${SLURM_TEST_TIMEOUT:-300}
WORK=$(mktemp -d /tmp/despin-slurm.XXXXXX)
PIDS=()

say() { echo "slurm test: $*"; }
fail() {
    echo "slurm test: FAILED: $*" >&2
    for log in "$WORK"/*.log; do
        [ -f "$log" ] && { echo "--- $log" >&2; tail -20 "$log" >&2; }
    done
    exit 1
}

cleanup() {
    local pid
    for pid in "${PIDS[@]}"; do
        kill "$pid" 2>/dev/null || true
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2>/dev/null || true
    done
    rm -rf "$WORK"
}
trap cleanup EXIT

[ -x "$DESPIN" ] || fail "no despin binary at $DESPIN (run cargo build --release first)"

# --- packages -------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
        fail "slurm-wlm and munge are not installed, and this machine cannot install them (needs root and apt-get)"
    fi
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends slurm-wlm munge >"$WORK/apt.log" 2>&1 ||
        { apt-get update >>"$WORK/apt.log" 2>&1 &&
            apt-get install -y --no-install-recommends slurm-wlm munge >>"$WORK/apt.log" 2>&1; } ||
        fail "could not install slurm-wlm and munge with apt-get (see above)"
fi

# --- munge ----------------------------------------------------------------
dd if=/dev/urandom of="$WORK/munge.key" bs=1024 count=1 status=none
chmod 400 "$WORK/munge.key"
munged --foreground --force --key-file="$WORK/munge.key" --socket="$WORK/munge.socket" \
    --pid-file="$WORK/munged.pid" --log-file="$WORK/munged.log" --seed-file="$WORK/munge.seed" \
    >>"$WORK/munged.log" 2>&1 &
PIDS+=($!)

# --- a one-node cluster -----------------------------------------------------
HOST=$(hostname -s)
CPUS=$(nproc)
mkdir -p "$WORK/state" "$WORK/spool"
cat >"$WORK/slurm.conf" <<EOF
ClusterName=despintest
SlurmctldHost=$HOST
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$WORK/munge.socket
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
NodeName=$HOST CPUs=$CPUS State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$WORK/slurm.conf
for _ in $(seq 50); do [ -S "$WORK/munge.socket" ] && break; sleep 0.1; done
[ -S "$WORK/munge.socket" ] || fail "munged did not start"
slurmctld -D -i -f "$SLURM_CONF" >>"$WORK/slurmctld.log" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >>"$WORK/slurmd.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do
    state=$(sinfo -h -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.2
done
[ "$state" = idle ] || fail "the node did not come up (sinfo says '${state:-nothing}')"
say "one-node cluster up on $HOST ($CPUS CPUs)"

# --- the campaign -----------------------------------------------------------
# 60 half-year runs in 15 chunks of 4: each task of 20 runs takes long enough
# to be cancelled in the middle. Paths with spaces check the quoting.
mkdir -p "$WORK/my scenarios"
SCENARIO="$WORK/my scenarios/slurm test.toml"
# The typical satellite of tests/fixtures, its tensor and moment as levels.
{
    printf 'name = "slurm-test"\nseed = 11\nhorizon_years = 0.5\n[sampling]\ndesign = "factorial"\n'
    sed -e 's/^scale_s_m4 = 62.5e3$/scale_s_m4 = { levels = [62.5e3, 125e3] }/' \
        -e 's/^magnitude_a_m2 = 10$/magnitude_a_m2 = { levels = [10, 20] }/' \
        -e 's/^direction = "x"$/direction = { levels = ["x", "y", "z"] }/' \
        "$ROOT/tests/fixtures/typical_satellite.toml"
    printf '[initial]\nomega_deg_s = 2.0\ndirection = { fibonacci = 5 }\n[analysis]\nwindow_years = 0.1\n'
} >"$SCENARIO"
grep -q 'levels = \["x", "y", "z"\]' "$SCENARIO" || fail "the fixture changed: $SCENARIO has no moment levels"

say "local reference run"
"$DESPIN" run "$SCENARIO" -o "$WORK/local" --threads "$CPUS" >"$WORK/local.log" 2>&1 || fail "local run failed"

wait_for_jobs() { # wait_for_jobs ID... : until none of them is queued or running
    local deadline=$((SECONDS + TIMEOUT)) ids
    ids=$(IFS=,; echo "$*")
    while [ -n "$(squeue -h -j "$ids" 2>/dev/null)" ]; do
        [ $SECONDS -lt $deadline ] || fail "jobs $ids still queued after ${TIMEOUT}s: $(squeue -j "$ids")"
        sleep 0.5
    done
}

submit() { # submit DIR : despin slurm --submit; sets ARRAY and MERGE
    local out
    out=$("$DESPIN" slurm "$SCENARIO" -o "$1" --tasks 3 --threads-per-task 1 --chunk 4 --submit 2>>"$WORK/submit.log") ||
        fail "despin slurm --submit failed: $(cat "$WORK/submit.log")"
    echo "$out" >>"$WORK/submit.log"
    ARRAY=$(echo "$out" | sed -n 's/^array job \([0-9]*\) .*/\1/p')
    MERGE=$(echo "$out" | sed -n 's/.*merge job \([0-9]*\)$/\1/p')
    [ -n "$ARRAY" ] && [ -n "$MERGE" ] || fail "no job ids in: $out"
}

# 1. submit, wait, compare.
ONE="$WORK/campaign one"
submit "$ONE"
say "submitted array $ARRAY and merge $MERGE"
wait_for_jobs "$ARRAY" "$MERGE"
[ -f "$ONE/runs.arrow" ] || fail "no merged runs.arrow; merge log: $(cat "$ONE/logs/merge.out" 2>/dev/null)"
cmp "$ONE/runs.arrow" "$WORK/local/runs.arrow" || fail "merged runs.arrow differs from the local run"
cmp "$ONE/regimes.arrow" "$WORK/local/regimes.arrow" || fail "merged regimes.arrow differs from the local run"
"$DESPIN" status "$ONE" | tee -a "$WORK/submit.log" | grep -q "60/60 runs finished in 3 of 3 shards, 0 failed; merged" ||
    fail "despin status does not say the campaign is merged: $("$DESPIN" status "$ONE")"
say "merged result identical to the local run"

# 2. submit, cancel task 2 in the middle, resubmit, compare.
TWO="$WORK/campaign two"
submit "$TWO"
deadline=$((SECONDS + TIMEOUT))
until ls "$TWO/shards/shard-2/chunks/"chunk-*.arrow >/dev/null 2>&1; do
    [ $SECONDS -lt $deadline ] || fail "task 2 never wrote a chunk"
    sleep 0.05
done
[ ! -f "$TWO/shards/shard-2/runs.arrow" ] || fail "task 2 finished before it could be cancelled"
scancel "${ARRAY}_2"
say "cancelled task ${ARRAY}_2 after its first chunk"
deadline=$((SECONDS + TIMEOUT))
while squeue -h -j "$ARRAY" -o %i 2>/dev/null | grep -q .; do
    [ $SECONDS -lt $deadline ] || fail "the other tasks did not finish"
    sleep 0.5
done
scancel "$MERGE" 2>/dev/null || true # its dependency can no longer be met
wait_for_jobs "$MERGE"
[ ! -f "$TWO/runs.arrow" ] || fail "a merge ran although a task was cancelled"
"$DESPIN" status "$TWO" | grep -q "not ready to merge" || fail "status does not say the cancelled campaign is unfinished"
# The runs shard 2/3 had finished when it was cancelled: those in the
# chunks it wrote and those in its journal since (`despin status` counts
# both), at least one chunk's worth.
partial=$("$DESPIN" status "$TWO/shards/shard-2" | sed -n 's/.*shard 2\/3: \([0-9]*\)\/20 runs finished.*/\1/p')
[ -n "$partial" ] && [ "$partial" -ge 1 ] || fail "status of the cancelled shard: $("$DESPIN" status "$TWO/shards/shard-2")"
say "resubmitting (shard 2 had finished $partial of its 20 runs)"
submit "$TWO"
wait_for_jobs "$ARRAY" "$MERGE"
[ -f "$TWO/runs.arrow" ] || fail "no merged runs.arrow after the resubmission: $(cat "$TWO/logs/merge.out" 2>/dev/null)"
cmp "$TWO/runs.arrow" "$WORK/local/runs.arrow" || fail "resubmitted runs.arrow differs from the local run"
grep -q "(0 computed, 20 resumed from disk)" "$TWO/logs/shard-1.out" || fail "shard 1 was computed again: $(cat "$TWO/logs/shard-1.out")"
grep -q "($((20 - partial)) computed, $partial resumed from disk)" "$TWO/logs/shard-2.out" ||
    fail "shard 2 did not resume its $partial finished runs: $(cat "$TWO/logs/shard-2.out")"
say "after a cancelled task and a resubmission: identical, and nothing finished was computed twice"
say "passed"
