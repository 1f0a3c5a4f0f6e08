#!/bin/bash
# A parameter sweep as a Slurm job array: each array task runs one shard of
# the sweep, and a second job merges the shards once all have succeeded.
#
#   sbatch --array=1-16 examples/slurm-sweep.sbatch my-sweep.toml results/
#   # then, with the job id sbatch printed:
#   sbatch --dependency=afterok:JOBID --wrap "formation sweep merge results/shard-* --out results/all"
#
# A failed or pre-empted task can be resubmitted as is (`sbatch --array=7 …`):
# it skips the runs its shard folder already holds. Every shard holds the same
# rows whatever the number of CPUs; merged, they are the unsharded sweep's.
#
#SBATCH --job-name=formation-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=formation-sweep-%A_%a.log

set -euo pipefail

sweep=${1:?usage: sbatch --array=1-N slurm-sweep.sbatch SWEEP.toml OUT_DIR}
out=${2:?usage: sbatch --array=1-N slurm-sweep.sbatch SWEEP.toml OUT_DIR}
task=${SLURM_ARRAY_TASK_ID:?not a Slurm array task (sbatch --array=1-N)}
# Array indices must run from 1 to the task count: shard I of N.
count=${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task}
jobs=${SLURM_CPUS_PER_TASK:-1}

formation sweep "$sweep" --out "$out/shard-$task" --shard "$task/$count" --jobs "$jobs"
