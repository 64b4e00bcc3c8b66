#!/bin/bash
# A tbus sweep as a Slurm job array without Python: each array task runs one
# interleaved shard (grid point i belongs to shard i mod N), a dependent job merges.
#
#   sbatch sweep_array.sbatch                  # the 16 shards
#   sbatch --dependency=afterok:<JOBID> --wrap \
#     "tbus sweep merge parts/part-*.csv --out sweep.csv"
#
#SBATCH --job-name=tbus-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=logs/%A_%a.out
set -euo pipefail
N=16
mkdir -p parts
tbus sweep --models both --speeds 20,30,40,50,60,70,80 \
  --param tyre_models.front.damping=600,800,1000,1200,1400 \
  --param tyre_models.rear.damping=600,800,1000,1200,1400 \
  --jobs "${SLURM_CPUS_PER_TASK}" \
  --shard "${SLURM_ARRAY_TASK_ID}/${N}" --out "parts/part-${SLURM_ARRAY_TASK_ID}.csv"
# A failed task reruns with --resume: it skips the rows its shard file already holds.
