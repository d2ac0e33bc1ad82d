#!/usr/bin/env bash
# A drillsweep sweep as a Slurm job array: each array task runs one shard,
# then one dependent job merges them.
#
#   sbatch --array=0-15 scripts/slurm-array.sh sweeps/regime-map-shale.toml
#   # when all tasks are done:
#   drillsweep merge results/regime-map-shale/shard-*-of-16 --out results/regime-map-shale/merged
#
# drillsweep reads SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT and
# SLURM_ARRAY_TASK_MIN itself; each task writes results/<name>/shard-K-of-N/.
# A task that is pre-empted or killed is resumed by resubmitting it: --resume
# keeps the chunks it had finished.
#SBATCH --job-name=drillsweep
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=drillsweep-%A_%a.log
set -euo pipefail
spec="${1:?usage: sbatch --array=0-N scripts/slurm-array.sh SPEC.toml}"
exec "${DRILLSWEEP:-drillsweep}" run "$spec" --threads "${SLURM_CPUS_PER_TASK:-1}" --resume --quiet --no-plot
