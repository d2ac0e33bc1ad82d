#!/usr/bin/env bash
# End-to-end test of scripts/slurm-array.sh on a real, single-node Slurm on
# localhost (Debian's slurm-wlm and munge; run as root; all traffic on
# 127.0.0.1). It submits a small grid as a 3-shard array with its dependent
# merge, a stepped array that must leave the merge refusing, a cancelled and
# requeued task, and a 3-task depth sweep; compares every merged table with
# an unsharded run; and stops the daemons by their pids.
#
#   scripts/test-slurm.sh [path/to/drillsweep]
#
# Not run by .ci/run: it installs and starts system daemons as root, and a
# daemon that fails to come up on a new machine would block a submission for
# a reason outside the project. Run it before a change to the shard or Slurm
# code (docs/sweeps.md says when it last passed).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/.." && pwd)"
bin="${1:-${CARGO_TARGET_DIR:-$HOME/.cache/drillsweep-target}/release/drillsweep}"
[ -x "$bin" ] || { echo "test-slurm: no binary at $bin (cargo build --release)" >&2; exit 2; }
[ "$(id -u)" = 0 ] || { echo "test-slurm: run as root (it starts munged, slurmctld, slurmd)" >&2; exit 2; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get install -y -q slurm-wlm munge >/dev/null
fi

work="$(mktemp -d /tmp/drillsweep-slurm.XXXXXX)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 1
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

# munge with its own key, socket and pid file.
mkdir -p "$work/munge" && chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed"
sleep 1
pids+=("$(cat "$work/munge/munged.pid")")

cpus="$(nproc)"
mkdir -p "$work/spool" "$work/state" "$work/jobs"
cat > "$work/slurm.conf" <<CONF
ClusterName=drillsweep-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -f "$SLURM_CONF" -i
slurmd -f "$SLURM_CONF"
for _ in $(seq 50); do [ -s "$work/slurmctld.pid" ] && [ -s "$work/slurmd.pid" ] && break; sleep 0.2; done
pids+=("$(cat "$work/slurmctld.pid")" "$(cat "$work/slurmd.pid")")
for _ in $(seq 100); do sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed)' && break; sleep 0.3; done
sinfo -h -o %T | grep -qE '^(idle|mixed)' || { echo "test-slurm: the node did not come up" >&2; cat "$work/slurmd.log" >&2; exit 1; }

# Wait for every job of the user to leave the queue.
drain() {
  for _ in $(seq 600); do [ -z "$(squeue -h -o %i)" ] && return 0; sleep 0.5; done
  echo "test-slurm: jobs still queued: $(squeue -h)" >&2; exit 1
}

cd "$work/jobs"
mkdir -p scripts
cp "$repo/scripts/slurm-array.sh" scripts/
mkdir -p sweeps
cat > sweeps/g.toml <<SPEC
name = "slurm-grid"
[window]
duration_s = 30.0
transient_s = 15.0
[grid]
chunk_cases = 2
[[grid.axis]]
name = "omega_mr_rpm"
values = [60.0, 90.0, 120.0, 150.0, 180.0]
[[grid.axis]]
name = "f_b_klbf"
values = [4.0, 8.0]
SPEC
cat > sweeps/d.toml <<SPEC
name = "slurm-depth"
[window]
duration_s = 30.0
transient_s = 15.0
[depth]
from_m = 1500.0
to_m = 1520.0
step_m = 1.0
continuation = "both"
start = "rotating"
segment_cases = 5
overlap_cases = 1
[[depth.well.intervals]]
from_m = 1400.0
to_m = 1600.0
lithology = "shale"
k_c_n_per_m = 6e6
wob_klbf = 4.395
rpm = 163.1
SPEC
same() { # same DIR_A DIR_B: cases and maxima equal but wall_ms
  "$py" - "$1" "$2" <<'PY'
import sys, polars as pl
for t in ["cases", "maxima"]:
    a = pl.read_parquet(f"{sys.argv[1]}/{t}.parquet"); b = pl.read_parquet(f"{sys.argv[2]}/{t}.parquet")
    a = a.drop([c for c in ["wall_ms"] if c in a.columns]); b = b.drop([c for c in ["wall_ms"] if c in b.columns])
    assert a.equals(b, null_equal=True), f"{t}: {sys.argv[1]} differs from {sys.argv[2]}"
print(f"same tables: {sys.argv[1]} = {sys.argv[2]}")
PY
}
py="$("$here/setup-python.sh")"

echo "== 1. contiguous array of 3 with its dependent merge"
DRILLSWEEP="$bin" scripts/slurm-array.sh submit sweeps/g.toml 3
drain
"$bin" run sweeps/g.toml --out whole-grid --quiet --no-plot
same results/slurm-grid/merged whole-grid

echo "== 2. a stepped array leaves shards unrun: the merge refuses"
rm -rf results/slurm-grid
sbatch --wait --array=0-2:2 --export=ALL,DRILLSWEEP="$bin" scripts/slurm-array.sh sweeps/g.toml 3 >/dev/null
if "$bin" merge results/slurm-grid/shard-0-of-3 results/slurm-grid/shard-2-of-3 --out results/slurm-grid/merged --no-plot 2>err.txt; then
  echo "test-slurm: a merge with shard 1/3 missing succeeded" >&2; exit 1
fi
grep -q "1/3" err.txt
echo "refused: $(cat err.txt)"

echo "== 3. the missing task submitted alone resumes shard 1 of 3"
sbatch --wait --array=1 --export=ALL,DRILLSWEEP="$bin" scripts/slurm-array.sh sweeps/g.toml 3 >/dev/null
test -s results/slurm-grid/shard-1-of-3/cases.parquet
"$bin" merge results/slurm-grid/shard-{0,1,2}-of-3 --out results/slurm-grid/merged --no-plot
same results/slurm-grid/merged whole-grid

echo "== 4. a task cancelled mid-run, requeued, keeps its chunks and finishes"
rm -rf results/slurm-grid
jid="$(sbatch --parsable --array=0-2 --export=ALL,DRILLSWEEP="$bin",DRILLSWEEP_TEST_PAUSE=batches:1 scripts/slurm-array.sh sweeps/g.toml 3)"
for _ in $(seq 200); do [ -e results/slurm-grid/shard-1-of-3/.chunks/paused ] && break; sleep 0.2; done
test -e results/slurm-grid/shard-1-of-3/.chunks/paused
scancel "${jid}"
drain
rm -f results/slurm-grid/shard-*/.chunks/paused
kept="$(ls results/slurm-grid/shard-1-of-3/.chunks | grep -c '^cases-' || true)"
[ "$kept" -ge 1 ] || { echo "test-slurm: the cancelled task kept no chunk" >&2; exit 1; }
sbatch --wait --array=0-2 --export=ALL,DRILLSWEEP="$bin" scripts/slurm-array.sh sweeps/g.toml 3 >/dev/null
"$bin" merge results/slurm-grid/shard-{0,1,2}-of-3 --out results/slurm-grid/merged --no-plot
same results/slurm-grid/merged whole-grid

echo "== 5. a depth sweep in 3 tasks"
DRILLSWEEP="$bin" scripts/slurm-array.sh submit sweeps/d.toml 3
drain
"$bin" run sweeps/d.toml --out whole-depth --quiet --no-plot
same results/slurm-depth/merged whole-depth

echo "test-slurm: all passed"
cleanup
trap - EXIT
rm -rf "$work"
