#!/usr/bin/env bash
# A drillsweep sweep as a Slurm job array: each array task runs one shard;
# a dependent job merges them when every task has finished.
#
# Submit both (from the repository, where results/ is written):
#   scripts/slurm-array.sh submit SPEC.toml N      # N shards: tasks 0..N-1
# or by hand:
#   sbatch --array=0-15 scripts/slurm-array.sh SPEC.toml 16
#   sbatch --dependency=afterok:<array job id> --wrap \
#     "drillsweep merge results/<name>/shard-*-of-16 --out results/<name>/merged"
#
# The shard count N is an argument, never taken from the running array, so
# a task resubmitted alone (`sbatch --array=5 scripts/slurm-array.sh SPEC 16`,
# after a pre-emption or a cancel) resumes shard 5 of 16 where it stopped:
# --resume keeps the chunks it had finished. Each task writes
# results/<name>/shard-K-of-N/; the merge refuses to finish while a shard is
# missing.
#
# The binary: $DRILLSWEEP if set, else `drillsweep` on the PATH, else
# target/release/drillsweep under the submit directory (cargo build --release).
# Threads: one per CPU Slurm gives the task; the default is one CPU, which
# any node has. Ask for more with `sbatch --cpus-per-task=8 ...` (a shard
# uses as many threads as it gets).
#SBATCH --job-name=drillsweep
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=drillsweep-%A_%a.log
set -euo pipefail

find_binary() {
  if [ -n "${DRILLSWEEP:-}" ]; then
    echo "$DRILLSWEEP"
  elif command -v drillsweep >/dev/null 2>&1; then
    command -v drillsweep
  elif [ -x "${SLURM_SUBMIT_DIR:-.}/target/release/drillsweep" ]; then
    echo "${SLURM_SUBMIT_DIR:-.}/target/release/drillsweep"
  else
    echo "slurm-array.sh: no drillsweep binary: set DRILLSWEEP, put drillsweep on the PATH, or run cargo build --release in the submit directory" >&2
    exit 2
  fi
}

if [ "${1:-}" = "submit" ]; then
  spec="${2:?usage: scripts/slurm-array.sh submit SPEC.toml N}"
  n="${3:?usage: scripts/slurm-array.sh submit SPEC.toml N}"
  bin="$(find_binary)"
  name="$("$bin" run "$spec" --print-name)"
  jobid="$(sbatch --parsable --array=0-$((n - 1)) --export=ALL,DRILLSWEEP="$bin" "$0" "$spec" "$n")"
  jobid="${jobid%%;*}"
  shards=()
  for ((k = 0; k < n; k++)); do shards+=("results/$name/shard-$k-of-$n"); done
  merge_id="$(sbatch --parsable --job-name=drillsweep-merge --dependency=afterok:"$jobid" \
    --output=drillsweep-merge-%j.log \
    --wrap "$(printf '%q ' "$bin" merge "${shards[@]}" --out "results/$name/merged" --force --no-plot)")"
  echo "array job $jobid ($n shards), merge job $merge_id into results/$name/merged"
  exit 0
fi

spec="${1:?usage: sbatch --array=0-N-1 scripts/slurm-array.sh SPEC.toml N}"
n="${2:?usage: sbatch --array=0-N-1 scripts/slurm-array.sh SPEC.toml N (N: the number of shards)}"
bin="$(find_binary)"
export DRILLSWEEP_SHARD_COUNT="$n"
exec "$bin" run "$spec" --threads "${SLURM_CPUS_PER_TASK:-1}" --resume --quiet --no-plot
