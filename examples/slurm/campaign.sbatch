#!/bin/bash
# One shard of a baton campaign per task of a Slurm job array (docs/campaign.md, "On a cluster"):
# task K of N runs `baton campaign ... --shard K/N` into $OUT/shards/K. Submit with submit.sh
# (the array, then merge.sbatch once every task has succeeded), or by hand:
#   sbatch --array=1-8 campaign.sbatch
# The campaign is set by the environment (sbatch exports it): BATON (the baton binary, default
# `baton` on PATH), PROTOCOL (workspace), N (1000), SEED (1), PARAMS (a parameter file, optional),
# OUT (campaign). Every task must see the same PARAMS path and OUT (a shared file system).
#SBATCH --job-name=baton-campaign
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=500M
#SBATCH --time=01:00:00
#SBATCH --output=baton-campaign-%A_%a.out
set -euo pipefail

baton=${BATON:-baton}
out=${OUT:-campaign}
k=${SLURM_ARRAY_TASK_ID:?run as a Slurm array task (sbatch --array=1-N)}
count=${SLURM_ARRAY_TASK_COUNT:?run as a Slurm array task (sbatch --array=1-N)}
params=()
if [ -n "${PARAMS:-}" ]; then params=(--params "$PARAMS"); fi

"$baton" campaign --protocol "${PROTOCOL:-workspace}" --n "${N:-1000}" --seed "${SEED:-1}" \
  "${params[@]}" --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$k/$count" --no-figures \
  --out "$out/shards/$k"
