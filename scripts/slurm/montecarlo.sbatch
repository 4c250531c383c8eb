#!/bin/bash
# Monte Carlo campaign of the sea-state-3 autoland as a Slurm job array: each
# array task runs one shard (a contiguous block of runs) into its own folder;
# `shipland merge` joins them afterwards. Submit from the repository root:
#
#   jobid=$(sbatch --parsable scripts/slurm/montecarlo.sbatch)
#   sbatch --dependency=afterok:$jobid --wrap 'shipland merge mc/shard* --out mc/all'
#
# The #SBATCH lines below are defaults: options given to sbatch override them,
# e.g. `sbatch --array=0-63 --cpus-per-task=4 ...`. The number of shards is the
# size of the array. The environment is passed on to the job, so
# `RUNS=1000 OUT_ROOT=/scratch/mc sbatch ...` changes the run count and where
# the shards go (then merge /scratch/mc/shard* instead of mc/shard*).
#SBATCH --job-name=autoland-mc
#SBATCH --array=0-15
#SBATCH --cpus-per-task=8
set -euo pipefail

RUNS=${RUNS:-16000}            # runs in the whole campaign, over all shards
OUT_ROOT=${OUT_ROOT:-mc}       # shard I writes to $OUT_ROOT/shardI
# One shard per array task. To rerun a single failed task, pass the original
# array size: `SHARDS=16 sbatch --array=5 scripts/slurm/montecarlo.sbatch`
# (it resumes from the runs that task had already finished).
SHARDS=${SHARDS:-$SLURM_ARRAY_TASK_COUNT}

shipland montecarlo models/autoland_sea_state_3.ron --runs "$RUNS" --seed 1 \
    --threads "$SLURM_CPUS_PER_TASK" \
    --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$OUT_ROOT/shard$SLURM_ARRAY_TASK_ID"
