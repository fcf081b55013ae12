#!/usr/bin/env bash
# slurm_local.sh BATON WORKDIR: runs examples/slurm/campaign.sbatch as the 3 tasks of a Slurm job
# array would (SLURM_ARRAY_TASK_ID 1..3, SLURM_ARRAY_TASK_COUNT 3), then merge.sbatch, and checks
# that the merged trials.csv and summary.json are byte-identical to the same campaign run whole.
set -euo pipefail
baton=$1 work=$2
scripts=$(cd "$(dirname "$0")/../../examples/slurm" && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work"
export BATON=$baton PROTOCOL=random N=9 SEED=3 OUT=$work/array
for k in 1 2 3; do
  SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_COUNT=3 SLURM_CPUS_PER_TASK=1 \
    bash "$scripts/campaign.sbatch" >/dev/null
done
bash "$scripts/merge.sbatch" >/dev/null
"$baton" campaign --protocol random --n 9 --seed 3 --no-figures --out "$work/whole" >/dev/null
echo "shards: $(ls "$OUT/shards" | tr '\n' ' ')"
for f in trials.csv summary.json; do
  cmp "$OUT/$f" "$work/whole/$f"
done
# A different campaign differs (the comparison can fail).
"$baton" campaign --protocol random --n 9 --seed 4 --no-figures --out "$work/other" >/dev/null
if cmp -s "$OUT/trials.csv" "$work/other/trials.csv"; then
  echo "seed 4 gave the same trials.csv as seed 3" >&2
  exit 1
fi
echo "merged shards equal the whole campaign"
